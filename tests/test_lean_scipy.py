"""scipy as the survey workers' fork server imports it (`roadprofile.lean_scipy`): without the
numpy submodules its array-API layer would import unused, numpy as ever afterwards, and the
same numbers (issue 19)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: numpy submodules scipy's array-API layer imports, which no computation here uses
UNUSED = ("numpy.f2py", "numpy.testing")

_NUMBERS = """
import numpy as np
from scipy import linalg, special
a = np.array([[0.0, 1.0], [-39.7, -6.1]]) * 0.0125
values = [special.ndtri(0.975), special.stdtrit(7, 0.975), *linalg.expm(a).ravel()]
print(json.dumps([float(v).hex() for v in values]))
"""


def _run(code: str) -> list:
    # -W error: a warning while scipy or numpy imports fails
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", "import json, sys\n" + code],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(SRC)),
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def test_scipy_is_imported_without_numpys_unused_submodules():
    loaded = f"print(json.dumps([m in sys.modules for m in {UNUSED!r}]))"
    (plain,) = _run("import scipy.special\n" + loaded)
    (lean,) = _run(
        "import roadprofile.lean_scipy\n"
        "import scipy.special, scipy.linalg\n" + loaded
    )
    assert lean == [False, False]
    if plain != [True, True]:
        pytest.skip("this scipy imports neither: roadprofile.lean_scipy has nothing to leave out")


def test_numpy_is_as_ever_afterwards():
    (found,) = _run(
        "import roadprofile.lean_scipy\n"
        "import numpy\n"
        "before = 'testing' in vars(numpy)\n"  # not imported: numpy's __getattr__ will
        "numpy.testing.assert_allclose(1.0, 1.0)\n"
        "real = numpy.testing is sys.modules['numpy.testing']\n"
        "import numpy.f2py\n"
        "print(json.dumps([before, real, hasattr(numpy.f2py, 'run_main'),"
        " type(numpy.f2py).__name__, type(numpy.polynomial).__name__]))"
    )
    assert found == [False, True, True, "module", "module"]


def test_scipys_copy_of_numpy_hands_on_to_the_real_submodules():
    (found,) = _run(
        "import roadprofile.lean_scipy\n"
        "import numpy\n"
        "from scipy._lib.array_api_compat import numpy as xp\n"
        "print(json.dumps([xp.testing.assert_allclose is"
        " __import__('numpy.testing').testing.assert_allclose,"
        " xp.polynomial.Polynomial is numpy.polynomial.Polynomial]))"
    )
    assert found == [True, True]


def test_the_same_numbers_as_scipy_imported_as_ever():
    (lean,) = _run("import roadprofile.lean_scipy\n" + _NUMBERS)
    (plain,) = _run(_NUMBERS)
    assert lean == plain


def test_importing_it_after_scipy_changes_nothing():
    (found,) = _run(
        "import scipy.special\n"
        "import numpy\n"
        "before = dict(vars(numpy))\n"
        "import roadprofile.lean_scipy\n"
        "print(json.dumps([dict(vars(numpy)) == before]))"
    )
    assert found == [True]
