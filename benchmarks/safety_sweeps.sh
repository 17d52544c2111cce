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
# The safety filter's sweeps (math S4.4; issue targets; tables in docs/controller.md).
#   bash benchmarks/safety_sweeps.sh targets [SEEDS]   # N = 64 at 5, 10, 50 Hz (default 0:100)
#   bash benchmarks/safety_sweeps.sh table [SEEDS]     # N = 16, 64, 128 x 5, 10, 20, 50 Hz
#   bash benchmarks/safety_sweeps.sh cost [SEEDS]      # N = 64, filter on against off
#   bash benchmarks/safety_sweeps.sh braking [SEEDS]   # N = 64 racecars that brake, 5 and 10 Hz
#     (config/racecar.yaml with the sensing radius the filter needs at 5 Hz; body overlaps
#     and dv/dt recomputed from trajectory.csv by benchmarks/bodies.py)
# Each run prints the tally line of formation-sim; seeds.csv of every run lands in $OUT.
set -euo pipefail
part=${1:-targets}
seeds=${2:-0:100}
out=${OUT:-bench_out/safety}
# the tightest start disc that places seeds 0-99 (0.1 m steps) plus 0.1 m; goals at R_f = 5N/8
disc() { case $1 in 16) echo 0.7;; 64) echo 1.2;; 128) echo 1.7;; esac; }
run() {
  local n=$1 hz=$2 filter=$3 duration=$4 name="n$1_${2}hz_$3"
  echo "== N = $n, $hz Hz, safety filter $filter, $duration s"
  formation-sim --controller pose --num-robots "$n" --init-radius "$(disc "$n")" \
    --formation-radius "$((5 * n / 8))" --rate-hz "$hz" --duration "$duration" \
    --safety-filter "$filter" --seeds "$seeds" --jobs 2 --no-figures --out "$out/$name" 2>/dev/null
}
braking() {
  local hz=$1 config="$out/racecar_64.yaml"
  mkdir -p "$out"
  sed 's/sensing_radius: 3.0/sensing_radius: 4.0/; s/init_radius: 2.5/init_radius: 6.0/' \
    config/racecar.yaml > "$config"
  echo "== N = 64 racecars braking at 4 m/s^2, $hz Hz, 150 s"
  formation-sim --config "$config" --num-robots 64 --formation-radius 40 --rate-hz "$hz" \
    --duration 150 --seeds "$seeds" --jobs 2 --no-figures --out "$out/braking_${hz}hz" 2>/dev/null
  python benchmarks/bodies.py --config "$config" --seeds "$seeds" --records "$out/braking_${hz}hz"
}
case $part in
  braking) for hz in 5 10; do braking "$hz"; done ;;
  targets) for hz in 5 10 50; do run 64 "$hz" on 150; done ;;
  table) for n in 16 64 128; do for hz in 5 10 20 50; do
           run "$n" "$hz" on $((n == 128 ? 250 : 150)); done; done ;;
  cost) for hz in 10 50; do for f in on off; do run 64 "$hz" "$f" 150; done; done ;;
  *) echo "usage: safety_sweeps.sh targets|table|cost|braking [SEEDS]" >&2; exit 2 ;;
esac
