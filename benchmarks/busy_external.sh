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
# plant: external without lockstep on a machine whose every core is busy: one busy loop
# per core for the whole of each run, the paper's 8-robot scenario, one run per seed.
#   bash benchmarks/busy_external.sh [SEEDS] [extra formation-launch options]
# (default seeds 0:5). Prints each run's verdict line and the tally.
set -euo pipefail
seeds=${1:-0:5}
shift || true
out=${OUT:-bench_out/busy_external}
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
busy=()
trap 'kill "${busy[@]}" 2>/dev/null || true' EXIT
for _ in $(seq "$(nproc)"); do python3 -c 'while True: pass' & busy+=($!); done
mkdir -p "$out"
passed=0
runs=0
for seed in $(seq "${seeds%%:*}" $((${seeds##*:} - 1))); do
  runs=$((runs + 1))
  rm -rf "$out/seed_$seed"      # formation-launch would write to a new folder beside it
  if formation-launch --plant external --seed "$seed" --duration 60 --out "$out/seed_$seed" \
       "$@" > "$out/seed_$seed.log" 2>&1; then
    passed=$((passed + 1))
  fi
  python3 - "$seed" "$out/seed_$seed/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))
print(f"seed {sys.argv[1]}: converged {s['converged']}, t_conv {s['t_conv']}, "
      f"collisions {s['collisions']}, min separation {s['min_separation']:.3f} m")
PY
done
echo "plant external, no lockstep, $(nproc) busy loops: $passed/$runs runs passed"
