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
Every source file carries a copyright notice and the Apache-2.0 header (ament_copyright).

ament_copyright runs on the package root, as `colcon test` and a user do.
"""
import re

from lint_settings import ROOT, SOURCES
import pytest

NOTICE = re.compile(r'^# Copyright (\d{4}) \S.*$', re.M)
LICENSE_LINE = '# Licensed under the Apache License, Version 2.0 (the "License");'
# ament_copyright on the package root wants a CONTRIBUTING.md beside LICENSE, naming the
# license's clause on contributions
CONTRIBUTING_CLAUSE = '5. Submission of Contributions.'


def source_files():
    for path in SOURCES + [ROOT / 'scripts', ROOT / '.ci']:
        files = [path] if path.is_file() else sorted(path.rglob('*'))
        yield from (f for f in files if f.is_file() and '__pycache__' not in f.parts
                    and (f.suffix in ('.py', '.sh') or f.name == 'run'))


@pytest.mark.linter
@pytest.mark.copyright
def test_copyright():
    try:
        from ament_copyright.main import main
    except ImportError:
        missing = []
        for path in source_files():
            head = '\n'.join(path.read_text().splitlines()[:16])
            if not NOTICE.search(head) or LICENSE_LINE not in head:
                missing.append(str(path.relative_to(ROOT)))
        assert missing == [], f'no copyright notice / license header: {missing}'
        assert 'Apache License' in (ROOT / 'LICENSE').read_text()
        assert CONTRIBUTING_CLAUSE in ' '.join((ROOT / 'CONTRIBUTING.md').read_text().split())
        return
    assert main(argv=[str(ROOT)]) == 0, 'Found errors'
