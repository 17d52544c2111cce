"""Control laws, selectable by name (SPEC S4).

Each is vectorised over robots and called as ``u = law(t, states, goals, neighbours)``, with
``reset`` on new goals.
"""
from .chained import ChainedController
from .paper import PaperController
from .pose import PoseController

LAWS = {c.name: c for c in (PaperController, ChainedController, PoseController)}


def make(cfg, n, ids=None):
    """The configured law for n robots; ``ids`` (default 0..n-1) name them to the law."""
    return LAWS[cfg.controller](cfg, n, ids)
