#!/usr/bin/env bash
# Set-up and the main job: the paper's 8-robot scenario as distributed ROS 2 nodes
# (8 agent processes + the supervisor), report and figures in run_out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
formation-launch --num-robots 8 --seed 0 --duration 60 --out run_out "$@"
