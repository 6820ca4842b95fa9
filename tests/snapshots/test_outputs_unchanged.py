"""Every command's output on the bundled data and the two-track survey is unchanged.

The expected outputs were recorded by ``record.py`` before the package was
rebuilt by job; a refactor must leave them byte-identical (paths, timestamps
and figure bytes dropped, see ``cases.normalise``).
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cases import CASES, expected, run  # noqa: E402


@pytest.mark.parametrize("name", sorted(CASES))
def test_command_output_is_byte_identical_to_the_recorded_one(name):
    assert run(name) == expected(name)
