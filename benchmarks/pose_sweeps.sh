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
# The `pose` law's figures in docs/controller.md ("Today's figures"): one seed sweep per row.
#   bash benchmarks/pose_sweeps.sh              # every row, ~35 min on 2 cores
#   bash benchmarks/pose_sweeps.sh n16 late     # the rows named
# Rows: paper (seeds 0:1000), n16, n32, n64 (120 s), paper_10hz, n16_10hz, paper_5hz, n16_5hz,
# late (held inputs jittered to 1-5 periods), four (4 robots, jitter 3, 30 s), pillars (the
# map, 90 s), intruder (90 s), racecar and box (bodies, checked from the records by bodies.py).
# Each prints its tally line (converged, collisions, min separation, t_conv, path efficiency);
# the run folders go under $OUT (default bench_out/pose_sweeps).
set -euo pipefail
out=${OUT:-bench_out/pose_sweeps}
sim() { formation-sim --controller pose --jobs 2 --no-figures --out "$out/$row" "$@" 2>/dev/null; }
n16=(--num-robots 16 --formation-radius 10 --init-radius 1.41421356)
row_paper() { sim --seeds 0:1000; }
row_n16() { sim --seeds 0:100 "${n16[@]}"; }
row_n32() { sim --seeds 0:100 --num-robots 32 --formation-radius 20 --init-radius 2.0; }
row_n64() {
  sim --seeds 0:100 --num-robots 64 --formation-radius 40 --init-radius 2.82842712 --duration 120
}
row_paper_10hz() { sim --seeds 0:100 --rate-hz 10; }
row_n16_10hz() { sim --seeds 0:100 "${n16[@]}" --rate-hz 10; }
row_paper_5hz() { sim --seeds 0:100 --rate-hz 5; }
row_n16_5hz() { sim --seeds 0:100 "${n16[@]}" --rate-hz 5; }
row_late() { sim --seeds 0:100 --hold-jitter 5; }
row_four() { sim --seeds 0:100 --num-robots 4 --formation-radius 5 --duration 30 --hold-jitter 3; }
row_pillars() { sim --seeds 0:100 --map config/maps/pillars.yaml --duration 90; }
row_intruder() { sim --seeds 0:100 --intruder=-10,0,0,1 --duration 90; }
row_racecar() { python3 benchmarks/bodies.py --config config/racecar.yaml --seeds 0:100; }
row_box() { python3 benchmarks/bodies.py --config config/box_body.yaml --seeds 0:100; }
rows=("$@")
if [[ ${#rows[@]} -eq 0 ]]; then
  rows=(paper n16 n32 n64 paper_10hz n16_10hz paper_5hz n16_5hz late four pillars intruder racecar
        box)
fi
for row in "${rows[@]}"; do
  if ! declare -F "row_$row" > /dev/null; then
    echo "pose_sweeps.sh: unknown row '$row'" >&2
    exit 2
  fi
done
for row in "${rows[@]}"; do
  echo "== $row"
  rm -rf "${out:?}/$row"
  start=$SECONDS
  "row_$row"
  echo "   ($((SECONDS - start)) s)"
done
