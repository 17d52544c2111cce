#!/usr/bin/env bash
# Set-up and the main job: the paper's 8-robot scenario, report and figures in run_out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
formation-sim --controller pose --num-robots 8 --seed 0 --duration 60 --out run_out "$@"
