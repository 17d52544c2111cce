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
# The README's numbers and figures, from runs of the current code: the tallies of the
# paper's and the chained law (20 seeds), their figures (seed 0), the main job's
# distributed run and a moving formation (config/escort.yaml). Prints the lines the README
# quotes; copies the figures to docs/figures/.
#   bash scripts/readme_figures.sh          (~4 min on 2 cores; needs the package installed)
set -euo pipefail
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
work=$(mktemp -d)
for law in paper chained; do
  formation-sim --controller "$law" --seeds 0:20 --duration 60 --jobs 2 --no-figures \
    --out "$work/$law" 2>/dev/null
done
formation-sim --controller paper --seed 0 --duration 60 --out "$work/paper_0" >/dev/null 2>&1
for fig in fig2_trajectories fig4_goal_distances; do
  cp "$work/paper_0/$fig.png" "docs/figures/paper_$fig.png"
done
formation-launch --num-robots 8 --seed 0 --duration 60 --out "$work/launch" | tail -n 1
for fig in fig2_trajectories fig3_inter_robot_distances fig4_goal_distances; do
  cp "$work/launch/$fig.png" "docs/figures/launch_$fig.png"
done
formation-sim --config config/escort.yaml --out "$work/escort" 2>/dev/null
for fig in fig2_trajectories fig6_formation_error; do
  cp "$work/escort/$fig.png" "docs/figures/escort_$fig.png"
done
python3 - "$work/launch/distances.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))[1:]
print(f"smallest recorded separation {min(min(map(float, r[1:])) for r in rows):.3f} m")
PY
rm -rf "$work"
