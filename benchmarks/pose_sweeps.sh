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
# The `pose` law's seed sweeps (issue targets; tallies recorded in docs/controller.md).
#   bash benchmarks/pose_sweeps.sh [SEEDS] [--rate-hz HZ] [--hold-jitter K]   # SEEDS default 0:100
# ~25 min for N = 8, 16, 32 on 2 cores, as long again for N = 64. Every further option is passed
# to each formation-sim run; the tally line gives path efficiency and t_conv / lower bound.
set -euo pipefail
seeds=0:100
if [[ $# -gt 0 && $1 != --* ]]; then seeds=$1; shift; fi
out=${OUT:-bench_out}
run() { name=$1; shift; echo "== $name"; formation-sim --controller pose --duration 60 --seeds "$seeds" \
          --jobs 2 --no-figures --out "$out/$name" "$@" 2>/dev/null; }
run n8 "$@"
run n16 --num-robots 16 --formation-radius 10 --init-radius 1.41421356 "$@"
run n32 --num-robots 32 --formation-radius 20 --init-radius 2.0 "$@"
run n64 --num-robots 64 --formation-radius 40 --init-radius 2.82842712 --duration 120 "$@"
