#!/usr/bin/env bash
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
# Set-up and the main job: the paper's 8-robot scenario as distributed ROS 2 nodes
# (8 agent processes + the supervisor), report and figures in run_out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
formation-launch --num-robots 8 --seed 0 --duration 60 --settle-time 5 --out run_out "$@"
