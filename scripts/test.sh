#!/usr/bin/env bash
# Set-up and the whole test suite: bash scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
python3 -m pytest -q test "$@"
