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
The sampled-data control loop and the cars it drives, shared by the simulator and the agents.

loop.py: ControlLoop, the law and the safety filter at each sample and the held input
between; plant.py: what an agent drives (its own bicycle, or a robot behind odometry and
cmd_vel), the contract and its pure parts; world.py and bullet_world.py: the cars of
`formation-world` behind a twist interface (the kinematic bicycle, pybullet's racecar).
"""
