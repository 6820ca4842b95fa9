"""Faults of the survey's process pool (issue 18): a worker killed while it reads a file, a
file that kills its worker twice, and the survey's own process killed under its workers.

The surveys run as `roadprofile survey` in a subprocess whose Python starts with a
``sitecustomize`` shim (on PYTHONPATH, so every worker runs it too, whatever the start
method) that wraps `roadprofile.survey.work.survey_file`: it kills its worker
(SIGKILL) on the file named in ``RP_FAULT_KILL`` (only while the marker file
``RP_FAULT_ONCE`` exists, deleting it first, when that is set), sleeps
``RP_FAULT_SLOW_S`` seconds per file, and makes a file named by its pid in the folder
``RP_FAULT_STARTED`` as it starts one.
"""

import multiprocessing
import os
import signal
import subprocess
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd
import pytest

import roadprofile as rp
from roadprofile import workers
from roadprofile.app.cli import EXIT_SOME_FAILED, main
from roadprofile.survey import work
from roadprofile.survey.pool import WORKER_DIED
from roadprofile.survey.table import read_table

psutil = pytest.importorskip("psutil")

SRC = Path(rp.__file__).resolve().parents[1]

SHIM = '''
import os, signal, time
from roadprofile.survey import work

_survey_file = work.survey_file


def survey_file(path, options):
    if path == os.environ.get("RP_FAULT_KILL"):
        once = os.environ.get("RP_FAULT_ONCE")
        if not once or os.path.exists(once):
            if once:
                os.remove(once)
            os.kill(os.getpid(), signal.SIGKILL)
    started = os.environ.get("RP_FAULT_STARTED")
    if started:  # a folder: each worker says it is in a file
        open(os.path.join(started, str(os.getpid())), "w").close()
    time.sleep(float(os.environ.get("RP_FAULT_SLOW_S", "0")))
    return _survey_file(path, options)


work.survey_file = survey_file
'''


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("faults")
    paths = []
    for k in range(5):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            left = rp.synthesize("B", length=300.0, dx=0.5, seed=k)
            right = rp.synthesize("C", length=300.0, dx=0.5, seed=k + 50)
        left = left.derive(name="LEFT", step="left")
        right = right.derive(name="RIGHT", step="right")
        paths.append(folder / f"run_{k}.erd")
        rp.write([left, right], paths[-1])
    shim = folder / "shim"
    shim.mkdir()
    (shim / "sitecustomize.py").write_text(SHIM)
    clean = folder / "clean.csv"
    # the reference: the same files surveyed in this process, without a pool
    assert main(["survey", *map(str, paths), "-o", str(clean), "--workers", "1"]) == 0
    return paths, shim, read_table(clean)


def survey(shim, paths, output, **environ):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(shim), str(SRC)]), **environ}
    argv = [sys.executable, "-m", "roadprofile", "survey", *map(str, paths), "-o", str(output),
            "--workers", "2"]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def test_a_file_that_kills_its_worker_twice_is_an_error_row_and_the_others_are_surveyed(
    files, tmp_path
):
    paths, shim, clean = files
    killer = str(paths[0])  # first: the first pool breaks at once
    output = tmp_path / "t.csv"
    run = survey(shim, paths, output, RP_FAULT_KILL=killer)
    out, err = run.communicate(timeout=60)
    assert run.returncode == EXIT_SOME_FAILED, err
    assert "internal error" not in err
    table = read_table(output)
    died = table[table["source"] == killer]
    assert len(died) == 1 and died["error"].iloc[0] == WORKER_DIED
    assert died["iri_m_per_km"].isna().all()
    others = table[table["source"] != killer].reset_index(drop=True)
    expected = clean[clean["source"] != killer].reset_index(drop=True)
    pd.testing.assert_frame_equal(others, expected)
    assert "1 failed" in out or WORKER_DIED in out, out


def test_a_worker_killed_once_is_retried_and_the_table_is_the_clean_one(files, tmp_path):
    paths, shim, clean = files
    marker = tmp_path / "die-once"
    marker.write_text("")
    output = tmp_path / "t.csv"
    run = survey(shim, paths, output, RP_FAULT_KILL=str(paths[0]), RP_FAULT_ONCE=str(marker))
    out, err = run.communicate(timeout=60)
    assert run.returncode == 0, err
    assert not marker.exists()  # the worker did die once
    pd.testing.assert_frame_equal(read_table(output), clean)


def alive(processes):
    found = []
    for process in processes:
        try:
            if process.status() != psutil.STATUS_ZOMBIE:
                found.append(process)
        except psutil.NoSuchProcess:
            pass
    return found


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_the_workers_exit_when_the_survey_is_killed(files, tmp_path, sig):
    paths, shim, _ = files
    started = tmp_path / "started"
    started.mkdir()
    run = survey(shim, paths * 4, tmp_path / "t.csv", RP_FAULT_SLOW_S="30",
                 RP_FAULT_STARTED=str(started))
    try:
        main_process = psutil.Process(run.pid)
        deadline = time.monotonic() + 60
        # both workers in their 30 s files; then every process under the survey's (the
        # workers, and their fork server and its resource tracker, if any)
        while (len(list(started.iterdir())) < 2 and time.monotonic() < deadline
               and run.poll() is None):
            time.sleep(0.1)
        workers = main_process.children(recursive=True)
        assert len(list(started.iterdir())) >= 2, (
            run.communicate()[1] if run.poll() is not None else ""
        )
        assert {p.pid for p in workers} >= {int(p.name) for p in started.iterdir()}
        run.send_signal(sig)
        run.wait(timeout=10)
        deadline = time.monotonic() + 5
        while alive(workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert alive(workers) == []
    finally:
        if run.poll() is None:
            run.kill()
        for process in alive(locals().get("workers", [])):
            process.kill()
        run.communicate()


def test_the_watchdog_ends_a_worker_whose_parent_died_without_a_signal(tmp_path):
    # the portable half of watch_parent: a child (no PR_SET_PDEATHSIG asked) whose parent
    # exits ends within a poll or two
    child_pid = tmp_path / "child"
    script = f"""
import os, sys, time
sys.path.insert(0, {str(SRC)!r})
from roadprofile import workers
pid = os.fork()
if pid == 0:
    workers.sys.platform = "no-prctl"  # the watchdog alone
    workers.watch_parent(os.getppid())
    open({str(child_pid)!r}, "w").write(str(os.getpid()))
    time.sleep(30)
    os._exit(0)
while not os.path.exists({str(child_pid)!r}) or not open({str(child_pid)!r}).read():
    time.sleep(0.05)
os._exit(0)
"""
    subprocess.run([sys.executable, "-c", script], timeout=30, check=True)
    child = psutil.Process(int(child_pid.read_text()))
    deadline = time.monotonic() + 5
    while alive([child]) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert alive([child]) == []


@pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods(),
    reason="the workers inherit the patch by fork",
)
def test_a_pool_of_the_callers_that_breaks_is_replaced_and_the_parts_kept(
    files, tmp_path, monkeypatch
):
    # rp.survey on the caller's ProcessPoolExecutor: its worker killed by one file, the
    # other files' rows come back (and their parts are written: --resume keeps them), the
    # killer's retry kills a worker of a pool of the survey's own, and it is an error row
    paths, _, clean = files
    killer = str(paths[3])
    survey_file = work.survey_file

    def killing(path, options):
        if path == killer:
            os.kill(os.getpid(), signal.SIGKILL)
        return survey_file(path, options)

    monkeypatch.setattr(work, "survey_file", killing)
    # the retry's pools of the survey's own forked too, so that they inherit the patch
    monkeypatch.setattr(workers, "START_METHOD", "fork")
    parts = tmp_path / "parts"
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as pool:
        table = rp.survey([str(p) for p in paths], executor=pool, parts=parts)
    died = table[table["source"] == killer]
    assert list(died["error"]) == [WORKER_DIED]
    others = table[table["source"] != killer].reset_index(drop=True)
    expected = clean[clean["source"] != killer].reset_index(drop=True)
    pd.testing.assert_frame_equal(others, expected, check_dtype=False)
    assert len(list(parts.iterdir())) == len(paths) - 1
