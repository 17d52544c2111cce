# Copyright 2026 formation_control developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Control laws, selectable by name (math S4).

Each is vectorised over robots and called as ``u = law(t, states, goals, neighbours)``, with
``reset`` on new goals.
"""
from .chained import ChainedController
from .paper import PaperController
from .pose import PoseController

LAWS = {c.name: c for c in (PaperController, ChainedController, PoseController)}


def make(cfg, n, ids=None, obstacles=None, team_size=None):
    """
    Return the configured law for n robots; ``ids`` (default 0..n-1) name them.

    ``obstacles``: the map's OccupancyMap, or None; the `pose` law drives round them.
    ``team_size``: the robots form independent teams of this many consecutive rows (default n).
    """
    law = LAWS[cfg.controller](cfg, n, ids, team_size)
    law.use_map(obstacles)
    return law
