#!/usr/bin/env bash
# Installs formation_control and everything it needs from PyPI (ROS 2 Jazzy wheels included).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check -e ".[ros,test]"
