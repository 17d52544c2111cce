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
The docstrings pass ament_pep257: its own where installed, else pydocstyle likewise.

ament_pep257 calls pydocstyle's ``check`` per file with the codes it selects and no property
decorators, so a ``@property`` docstring is held to D401 (imperative mood) too; the
fallback calls ``check`` the same way.
"""
from lint_settings import PEP257_IGNORE, python_files, SOURCES
import pytest


def pydocstyle_errors(files):
    """Return pydocstyle's errors in ``files`` as ament_pep257 finds them: path:line code."""
    from pydocstyle.checker import check
    return [f'{e.filename}:{e.line} {e.code} {e.short_desc}'
            for e in check([str(f) for f in files], ignore=PEP257_IGNORE.split(','))
            if hasattr(e, 'code')]


def test_the_fallback_holds_properties_to_the_imperative_mood(tmp_path):
    source = tmp_path / 'sample.py'
    source.write_text('class A:\n    """A."""\n\n    @property\n    def x(self):\n'
                      '        """The x coordinate."""\n        return 1\n')
    assert [e.split()[1] for e in pydocstyle_errors([source])] == ['D401']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    try:
        from ament_pep257.main import main
    except ImportError:
        errors = pydocstyle_errors(python_files(SOURCES))
        assert errors == [], '\n'.join(errors)
        return
    assert main(argv=[str(p) for p in SOURCES]) == 0, 'Found code style errors / warnings'
