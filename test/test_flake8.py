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

"""The code passes ament_flake8: its own where installed, else flake8 with its settings."""
import subprocess
import sys

from lint_settings import FLAKE8, ROOT, SOURCES
import pytest


@pytest.mark.linter
@pytest.mark.flake8
def test_flake8():
    try:
        from ament_flake8.main import main_with_errors
    except ImportError:
        r = subprocess.run([sys.executable, '-m', 'flake8', *FLAKE8, *map(str, SOURCES)],
                           cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0 and r.stderr == '', r.stdout + r.stderr
        return
    rc, errors = main_with_errors(argv=[str(ROOT)])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
