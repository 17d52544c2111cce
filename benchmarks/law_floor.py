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
The law's floor: a formation-sim run whose pose law costs nothing.

``formation-sim`` with its arguments, the pose law's step replaced by zero inputs, so every
other part of the run is as it is: the start-up and imports, sensing, the safety filter, the
plant's flow, the measures, trajectory.csv and the figures. Its wall time is the least any
law, compiled or not, can bring one run to; reference_compare.py prints it beside the run
(what limits the single-run speed targets). The robots stand still at their start
poses, so sensing costs what it costs in the start disc for the whole run: at N = 1000 a
little more than in a run, where the team spreads out.

    python benchmarks/law_floor.py --seed 1 --duration 60 --out /tmp/floor
"""
import sys

from formation_control.controllers.pose import law
from formation_control.sim import cli
import numpy as np


def zero_inputs(_law, _t, q, _goals, _nbrs):
    """Return V = omega = 0 for every robot, at no cost."""
    return np.zeros((len(q), 2))


def main(argv=None):
    """Run formation-sim with the pose law's step replaced by :func:`zero_inputs`."""
    law.PoseController.__call__ = zero_inputs
    return cli.main(argv)


if __name__ == '__main__':
    sys.exit(main())
