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

"""The docstrings pass ament_pep257: its own where installed, else pydocstyle likewise."""
import subprocess
import sys

from lint_settings import PEP257_IGNORE, ROOT, SOURCES
import pytest


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    try:
        from ament_pep257.main import main
    except ImportError:
        r = subprocess.run([sys.executable, '-m', 'pydocstyle', f'--ignore={PEP257_IGNORE}',
                            '--match=.*\\.py', '--match-dir=[^\\._].*', *map(str, SOURCES)],
                           cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        return
    assert main(argv=[str(p) for p in SOURCES]) == 0, 'Found code style errors / warnings'
