"""Start-up: what `import vehicle` and the command line import before any work is asked for.

Each check runs in a fresh interpreter (the modules this test process has loaded say
nothing about a cold start) and looks at ``sys.modules``, not at the clock: an import set
does not flake on a loaded machine.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
HEAVY = ("pandas", "scipy.stats", "matplotlib", "statsmodels")
# what the command line never needs for an analysis or its help: plots, the report, the
# regression front end (statsmodels.api), and a progress bar when not on a terminal
NOT_FOR_ANALYZE = (
    "matplotlib",
    "jinja2",
    "statsmodels.api",
    "statsmodels.stats.diagnostic",
    "tqdm",
)


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(SRC), env.get("PYTHONPATH")]))
    return env


def _run(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=_env()
    )
    return out.stdout


def _modules_after_cli(*argv: str) -> set[str]:
    """The modules loaded once ``roadprofile ARGV`` has run (stdout discarded)."""
    code = (
        "import sys, io, json, contextlib\n"
        "from roadprofile.app.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        f"        main({list(argv)!r})\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    return set(json.loads(_run(code).splitlines()[-1]))


def _loaded(modules: set[str], name: str) -> bool:
    return name in modules or any(m.startswith(name + ".") for m in modules)


def test_import_vehicle_loads_nothing_heavy():
    code = (
        "import sys, json, vehicle\n"
        f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))\n"
    )
    assert json.loads(_run(code)) == []


def test_the_survey_command_starts_its_workers_before_numpy_loads():
    """`roadprofile.command` starts a survey's fork server first: what it imports to do so
    (the package, `roadprofile.survey.startup`) must not load numpy, or the workers' own
    imports would wait for it (about 0.15 s)."""
    code = (
        "import sys, json\n"
        "import roadprofile, roadprofile.command, roadprofile.survey.startup\n"
        "print(json.dumps([m for m in ('numpy', 'pandas', 'scipy') if m in sys.modules]))\n"
    )
    assert json.loads(_run(code)) == []
    code = "import roadprofile as rp\nprint(rp.Profile.__module__, rp.ProfileError.__name__)\n"
    assert _run(code).split() == ["roadprofile.profile", "ProfileError"]


def test_vehicle_names_are_the_functions_after_a_lazy_import():
    code = (
        "import inspect, vehicle\n"
        "from vehicle.halfcar import HalfCar\n"
        "from vehicle.simulate import simulate\n"
        "from vehicle.sweep import sweep, Thresholds\n"
        "from vehicle.iso2631 import iso2631\n"
        "from vehicle.spectral import random_response\n"
        "ok = (vehicle.HalfCar is HalfCar and vehicle.simulate is simulate\n"
        "      and vehicle.sweep is sweep and vehicle.Thresholds is Thresholds\n"
        "      and vehicle.iso2631 is iso2631 and vehicle.random_response is random_response\n"
        "      and inspect.isfunction(vehicle.simulate) and inspect.isfunction(vehicle.sweep))\n"
        "print(ok)\n"
    )
    assert _run(code).strip() == "True"


@pytest.mark.parametrize("first", ["simulate", "sweep", "iso2631"])
def test_a_submodule_imported_before_its_function_does_not_shadow_it(first):
    code = (
        f"import vehicle, vehicle.{first} as _\n"
        "import inspect, sys\n"
        f"f = vehicle.{first}\n"
        f"print(inspect.isfunction(f), f is getattr(sys.modules['vehicle.{first}'], '{first}'))\n"
    )
    assert _run(code).split() == ["True", "True"]


def test_vehicle_submodules_are_reachable_as_attributes():
    code = "import vehicle; print(vehicle.halfcar.__name__, vehicle.spectral.__name__)"
    assert _run(code).split() == ["vehicle.halfcar", "vehicle.spectral"]


@pytest.mark.parametrize("argv", [["--help"], ["analyze", "--help"]], ids=" ".join)
def test_help_imports_no_library_dependency(argv):
    modules = _modules_after_cli(*argv)
    loaded = [m for m in (*HEAVY, *NOT_FOR_ANALYZE, "scipy") if _loaded(modules, m)]
    assert loaded == []


def test_analyze_imports_only_what_the_analysis_needs():
    modules = _modules_after_cli("analyze")
    loaded = [m for m in NOT_FOR_ANALYZE if _loaded(modules, m)]
    assert loaded == []


def test_the_normality_tests_are_the_public_statsmodels_functions():
    from statsmodels.stats import diagnostic, stattools

    from roadprofile import stats

    assert stats._normal_ad() is diagnostic.normal_ad
    assert stats._lilliefors_test() is diagnostic.lilliefors
    assert stats._jarque_bera_test() is stattools.jarque_bera


def test_the_iso8608_fit_uses_the_statsmodels_api_objects():
    import statsmodels.api as sm

    from roadprofile.iso8608.regression import Statsmodels

    names = Statsmodels()
    assert names.OLS is sm.OLS and names.GLM is sm.GLM and names.add_constant is sm.add_constant
    assert names.families is sm.families


def test_library_modules_import_scipy_only_when_a_function_needs_it():
    modules = (
        "roadprofile.spectrum",
        "roadprofile.iso8608",
        "roadprofile.passes",
        "roadprofile.repeatability",
        "roadprofile.detrending",
        "roadprofile.synthesis.gaussian",
        "roadprofile.synthesis.tracks",
        "roadprofile.stats",
    )
    code = (
        f"import sys, json\nfor m in {modules!r}: __import__(m)\n"
        "print(json.dumps([m for m in sys.modules if m == 'scipy' or m.startswith('scipy.')"
        " or m.split('.')[0] in ('pandas', 'statsmodels')]))\n"
    )
    assert json.loads(_run(code)) == []


def test_a_bar_that_is_not_drawn_does_not_import_tqdm():
    code = (
        "import io, sys\nfrom roadprofile.app.progress import bar\n"
        "assert list(bar([1, 2], 'x', stream=io.StringIO())) == [1, 2]\n"
        "print('tqdm' in sys.modules)\n"
    )
    assert _run(code).strip() == "False"


def test_the_survey_subpackage_imported_first_does_not_shadow_rp_survey():
    code = (
        "import inspect, roadprofile as rp\n"
        "from roadprofile.survey import connect, executors\n"
        "from roadprofile.survey.network import survey\n"
        "print(inspect.isfunction(rp.survey), rp.survey is survey)\n"
    )
    assert _run(code).split() == ["True", "True"]


def test_the_survey_task_unpickles_in_a_fresh_process():
    import pickle

    from roadprofile.survey.work import survey_files

    code = f"import pickle\nf = pickle.loads({pickle.dumps(survey_files)!r})\nprint(f.__module__)"
    assert _run(code).strip() == "roadprofile.survey.work"


def test_rp_coherence_is_one_module_however_it_is_reached():
    code = (
        "import roadprofile as rp\nimport roadprofile.coherence as c\n"
        "from roadprofile.coherence import MODELS\n"
        "from roadprofile.synthesis import coherence\n"
        "print(rp.coherence is c is coherence, MODELS is coherence.MODELS)\n"
    )
    assert _run(code).split() == ["True", "True"]
