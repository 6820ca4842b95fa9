"""The vehicle package's public names are its functions, whatever is imported first."""

import pytest

from tests.conftest import run_python


@pytest.mark.parametrize("module", ["simulate", "sweep", "iso2631", "spectral", "halfcar"])
def test_public_functions_survive_a_direct_submodule_import(module):
    code = (
        f"import vehicle.{module}, vehicle, inspect;"
        "names = ('simulate', 'sweep', 'iso2631', 'random_response', 'HalfCar');"
        "bad = [n for n in names if inspect.ismodule(getattr(vehicle, n))];"
        "print(','.join(bad))"
    )
    assert run_python(code) == ""


def test_import_vehicle_does_not_import_matplotlib():
    code = "import sys, vehicle; print('matplotlib' in sys.modules)"
    assert run_python(code) == "False"
