"""What every control law offers the simulator and the agent node."""


class Law:
    """A law for n robots: ``u = law(t, states, goals, neighbours)``, (N, 2) inputs.

    ``events`` lists mode switches (t, robot id, old, new) for the caller to log and clear;
    ``mode`` is each robot's mode index, or None for a law without modes.
    """

    name = ''
    mode = None

    def __init__(self, cfg, n, ids=None):
        self.cfg = cfg
        self.events = []

    def reset(self, states, goals, known_goals=None, rows=None):
        """New goals for ``rows`` (bool (N,), default all; the others keep their state);
        ``known_goals`` (M, 2): every goal position the law may know, its robots' own
        included (default: the rows of ``goals``)."""

    def replan(self, goals, known_goals=None):
        """Other robots' goals changed (``known_goals`` as in reset); the robots' own did not."""

    def plan(self, i=0):
        """A line on robot i's current plan, for a log; empty for a law without one."""
        return ''

    def stats(self):
        return {}
