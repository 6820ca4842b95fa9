"""The vehicle package's public names are its functions, whatever is imported first."""

import subprocess
import sys

import pytest


@pytest.mark.parametrize("module", ["simulate", "sweep", "iso2631", "spectral", "halfcar"])
def test_public_functions_survive_a_direct_submodule_import(module):
    code = (
        f"import vehicle.{module}, vehicle, inspect;"
        "names = ('simulate', 'sweep', 'iso2631', 'random_response', 'HalfCar');"
        "bad = [n for n in names if inspect.ismodule(getattr(vehicle, n))];"
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_import_vehicle_does_not_import_matplotlib():
    code = "import sys, vehicle; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
