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

"""
What the ament linters check, for a tree without ament_lint (a pip install).

ament_flake8 is flake8 with the plugins flake8-builtins, -comprehensions, -docstrings,
-import-order and -quotes and these settings; ament_pep257 is pydocstyle ignoring these
codes. test_flake8.py and test_pep257.py run ament's own tools where they are installed (a
colcon workspace) and these otherwise.
"""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [ROOT / p for p in ('formation_control', 'test', 'benchmarks', 'launch', 'scripts',
                              'setup.py')]
FLAKE8 = ['--extend-ignore=B902,C816,D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404,'
          'I202', '--import-order-style=google', '--max-line-length=99']
PEP257_IGNORE = 'D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404'


def python_files(sources):
    """Yield the .py files of ``sources`` (files or folders), hidden and dunder folders skipped."""
    for source in sources:
        if source.is_file():
            yield source
            continue
        yield from sorted(f for f in source.rglob('*.py')
                          if not any(part.startswith(('.', '_'))
                                     for part in f.relative_to(source).parent.parts))
