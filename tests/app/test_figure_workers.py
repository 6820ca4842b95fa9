"""The report's figures drawn by worker processes (roadprofile.app.figure_workers).

The command's report must be the same, byte for byte, whether its figures are drawn by the
workers or in its own process; the workers must really draw them (the command's process
never imports matplotlib); a worker that dies costs nothing but time; the workers' imports
hold no scipy (what makes them ready before the analysis ends); and they die with the
command.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np
import psutil
import pytest

SRC = Path(__file__).resolve().parents[2] / "src"

# the command's report, and whether this process imported matplotlib (the workers drew)
_REPORT = """
import sys
sys.path.insert(0, {src!r})
sys.argv = ["roadprofile", "report", "-o", {out!r}]
{before}
from roadprofile.command import main
code = main()
print(code, "matplotlib" in sys.modules)
"""


def _report(tmp_path: Path, name: str, workers: str, before: str = "") -> tuple[str, str]:
    out = tmp_path / f"{name}.html"
    script = _REPORT.format(src=str(SRC), out=str(out), before=before)
    env = dict(os.environ, ROADPROFILE_FIGURE_WORKERS=workers, PYTHONPATH=str(SRC))
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.split()[-2:], _without_time(out.read_text(encoding="utf-8"))


def _without_time(page: str) -> str:
    """The page without its creation time (to the minute: two runs may straddle one)."""
    return re.sub(r"\d{4}-\d\d-\d\d \d\d:\d\d", "<created>", page)


def test_the_report_is_the_same_drawn_by_the_workers_or_in_process(tmp_path):
    (code, imported), by_workers = _report(tmp_path, "workers", "2")
    assert (code, imported) == ("0", "False")  # the workers drew every figure
    (code, imported), in_process = _report(tmp_path, "here", "0")
    assert (code, imported) == ("0", "True")
    assert by_workers.count("data:image/png;base64,") == 7
    assert by_workers == in_process


def test_a_killed_worker_costs_only_time_the_figures_are_drawn_here(tmp_path):
    # both workers killed once started: every figure is drawn in the command's process
    kill = """
import os, signal
from roadprofile.app import figure_workers
figure_workers.start()
pool = figure_workers._pool()
for pid in list(pool._processes):
    os.kill(pid, signal.SIGKILL)
"""
    (code, imported), page = _report(tmp_path, "killed", "2", before=kill)
    assert (code, imported) == ("0", "True")
    (_, _), in_process = _report(tmp_path, "here", "0")
    assert page == in_process


def test_a_bad_number_of_figure_workers_is_refused_naming_the_variable(tmp_path):
    env = dict(os.environ, ROADPROFILE_FIGURE_WORKERS="many", PYTHONPATH=str(SRC))
    done = subprocess.run(
        [sys.executable, "-m", "roadprofile", "report", "-o", str(tmp_path / "r.html")],
        capture_output=True, text=True, env=env, timeout=120,
    )
    assert done.returncode == 2
    assert "ROADPROFILE_FIGURE_WORKERS='many'" in done.stderr
    assert "from 0" in done.stderr
    assert not (tmp_path / "r.html").exists()


def test_the_figure_workers_import_no_scipy():
    # what lets the workers be ready before the analysis ends: their fork server imports
    # matplotlib and what the analysis is made of, and none of it imports scipy
    code = f"""
import importlib, sys
sys.path.insert(0, {str(SRC)!r})
from roadprofile.app.figure_workers import FIGURE_MODULES
for name in ("roadprofile.lifeline", *FIGURE_MODULES):
    importlib.import_module(name)
print(sorted({{m.split(".")[0] for m in sys.modules}} & {{"scipy", "statsmodels"}}))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(SRC)))
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_a_worker_unpickles_the_reports_analysis_without_importing_anything(tmp_path):
    # the fork server imports every module the analysis is made of: a worker's first figure
    # does not import them on the critical path (80 ms on both workers, after the analysis)
    import pickle

    import roadprofile as rp
    from roadprofile.app.analysis import analyze

    passes = rp.datasets.walking_profiler()
    analysis = analyze(passes, sources=["a", "b", "c"][: len(passes)], smoothness=True)
    assert analysis.smoothness is not None and analysis.sweep is not None
    assert analysis.fits and analysis.spectrum is not None
    data = tmp_path / "analysis.pickle"
    with data.open("wb") as file:  # its read-only mappings as dicts (the workers' are alike)
        pickler = pickle.Pickler(file)
        pickler.dispatch_table = {types.MappingProxyType: lambda m: (dict, (dict(m),))}
        pickler.dump(analysis)
    code = f"""
import importlib, pickle, sys
sys.path.insert(0, {str(SRC)!r})
from roadprofile.app.figure_workers import FIGURE_MODULES
for name in ("roadprofile.lifeline", *FIGURE_MODULES):
    importlib.import_module(name)
before = set(sys.modules)
analysis = pickle.loads(open({str(data)!r}, "rb").read())
print(len(vars(analysis)), sorted(set(sys.modules) - before))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(SRC)))
    assert done.returncode == 0, done.stderr
    count, imported = done.stdout.split(maxsplit=1)
    assert int(count) > 10
    assert imported.strip() == "[]"


def test_the_fork_server_leaves_its_objects_out_of_the_workers_collections():
    # its preload ends by freezing what it made (gc.freeze): a worker's cyclic collections
    # do not traverse the modules, caches and figures it inherits
    code = f"""
import gc, importlib, sys
sys.path.insert(0, {str(SRC)!r})
from roadprofile.app.figure_workers import FIGURE_MODULES
for name in ("roadprofile.lifeline", *FIGURE_MODULES):
    importlib.import_module(name)
print(gc.get_freeze_count(), len(gc.get_objects()))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(SRC)))
    assert done.returncode == 0, done.stderr
    frozen, tracked = map(int, done.stdout.split())
    assert frozen > 100_000
    assert tracked < frozen / 100


def test_the_fork_server_starts_before_numpy_is_imported():
    # the command imports this module and starts the fork server first: nothing heavy
    # before it; a bad ROADPROFILE_FIGURE_WORKERS is left to the command (no server, no error)
    code = f"""
import sys
sys.path.insert(0, {str(SRC)!r})
from roadprofile.app import figure_workers
figure_workers.start_for(["report"])
print(sorted({{m.split(".")[0] for m in sys.modules}} & {{"numpy", "pandas", "matplotlib"}}))
print(bool(figure_workers._POOL))
"""
    env = dict(os.environ, PYTHONPATH=str(SRC), ROADPROFILE_FIGURE_WORKERS="many")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["[]", "False"]


def _alive(processes):
    return [p for p in processes if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]


def test_the_figure_workers_exit_when_the_command_is_killed(tmp_path):
    # the fork server and the workers are started at once; SIGKILL of the command while it
    # analyses leaves none of them alive
    env = dict(os.environ, ROADPROFILE_FIGURE_WORKERS="2", PYTHONPATH=str(SRC))
    run = subprocess.Popen(
        [sys.executable, "-m", "roadprofile", "report", "-o", str(tmp_path / "r.html")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
    )
    children = []
    try:
        main_process = psutil.Process(run.pid)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and run.poll() is None:
            children = main_process.children(recursive=True)
            if len(children) >= 3:  # the fork server and its two workers
                break
            time.sleep(0.02)
        assert len(children) >= 3, run.communicate()[1] if run.poll() is not None else ""
        run.kill()
        run.wait(timeout=10)
        deadline = time.monotonic() + 5
        while _alive(children) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _alive(children) == []
    finally:
        if run.poll() is None:
            run.kill()
        for process in _alive(children):
            process.kill()
        run.communicate()


def test_the_normal_curve_is_scipys_exactly():
    from scipy.stats import norm

    from roadprofile.stats import normal_density

    x = np.linspace(-0.02, 0.03, 20_001)
    for mean, std in [(0.0, 1.0), (0.004, 0.0031), (-1e-3, 2e-5)]:
        assert np.array_equal(normal_density(x, mean, std), norm.pdf(x, mean, std))


@pytest.mark.parametrize("name", ["vehicle.halfcar", "vehicle.sweep", "vehicle.plot"])
def test_the_ride_models_import_without_scipy(name):
    code = f"import sys; sys.path.insert(0, {str(SRC)!r}); import {name}; " \
           "print('scipy' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(SRC)))
    assert done.stdout.strip() == "False", done.stderr


@pytest.mark.parametrize(
    ("argv", "starts"),
    [
        (["report"], True),
        (["report", "run1.csv", "-o", "r.html"], True),
        (["analyze", "run1.csv", "--report", "r.html"], True),
        (["analyze", "run1.csv", "--report=r.html"], True),
        (["analyze", "run1.csv"], False),  # no figure drawn
        (["report", "--help"], False),
        (["survey", "net"], False),
        ([], False),
    ],
)
def test_the_command_starts_the_figure_workers_before_parsing_only_for_a_report(
    monkeypatch, argv, starts
):
    from roadprofile.app import figure_workers

    started = []
    monkeypatch.setattr(figure_workers, "start", lambda: started.append(True))
    figure_workers.start_for(argv)
    assert started == ([True] if starts else [])


def test_a_bad_number_of_workers_before_parsing_is_left_to_the_command_to_tell(monkeypatch):
    from roadprofile.app import figure_workers

    monkeypatch.setenv("ROADPROFILE_FIGURE_WORKERS", "-1")
    figure_workers.start_for(["report"])  # no error here: the command says it, exit 2
    assert not figure_workers._POOL


def test_the_command_run_in_another_process_draws_its_figures_there(tmp_path, cli):
    # a fork server is one per process: the CLI called as a function (as these tests do)
    # starts none, so that a survey in the same process gets its own
    from roadprofile.app import figure_workers

    result = cli("report", "-o", tmp_path / "r.html")
    assert result.code == 0, result.err
    assert not figure_workers._POOL
    assert (tmp_path / "r.html").read_text(encoding="utf-8").count("data:image/png") == 7
