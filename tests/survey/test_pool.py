"""The survey's pool: its workers are forked warm by a fork server (issue 19, goal 3)."""

import multiprocessing
import os

import pytest

from roadprofile.survey.pool import WORKER_MODULES, new_pool, worker_context

pytestmark = pytest.mark.skipif(
    "forkserver" not in multiprocessing.get_all_start_methods(), reason="no fork server here"
)

#: what a worker has imported when it is handed its first task (a builtin: imports nothing)
IMPORTED = "[m in __import__('sys').modules for m in {modules!r}]"


def test_the_workers_start_from_a_fork_server_safe_with_threads():
    assert worker_context().get_start_method() == "forkserver"
    with new_pool(1) as pool:
        parent = pool.submit(os.getppid).result()
    assert parent != os.getpid()  # forked by the fork server, not by this process


def test_a_worker_has_the_library_imported_before_its_first_file():
    modules = ("scipy.signal", "pandas", "roadprofile.survey.work", "roadprofile.iso8608")
    assert set(modules) <= set(WORKER_MODULES)
    with new_pool(2) as pool:
        found = pool.submit(eval, IMPORTED.format(modules=modules)).result()
    assert found == [True] * len(modules)


def test_the_watchdog_initializer_still_runs_in_each_worker():
    code = "[t.name for t in __import__('threading').enumerate()]"
    with new_pool(1) as pool:
        threads = pool.submit(eval, code).result()
    assert "roadprofile-watchdog" in threads


@pytest.mark.parametrize(
    ("argv", "starts"),
    [
        (["survey", "net", "-o", "t.parquet"], True),
        (["survey", "net", "--workers", "2"], True),
        (["survey", "net", "--workers", "1"], False),  # this process surveys
        (["survey", "net", "--workers=1"], False),
        (["survey", "net", "--scheduler", "tcp://h:8786"], False),  # a cluster's workers
        (["survey", "--help"], False),
        (["analyze", "road.erd"], False),
        ([], False),
    ],
)
def test_python_m_roadprofile_starts_a_surveys_workers_before_parsing(
    monkeypatch, argv, starts
):
    from roadprofile.survey import startup

    started = []
    monkeypatch.setattr(startup, "start_workers_early", lambda: started.append(True))
    startup.start_workers_for(argv)
    assert started == ([True] if starts else [])


def test_the_workers_start_before_the_command_imports_anything_heavy():
    # `roadprofile survey` starts the fork server from `roadprofile.command` before the
    # command line is imported: that path imports neither pandas nor the survey's work
    import subprocess
    import sys

    code = (
        "import sys; import roadprofile.command, roadprofile.survey.startup; "
        "print(sorted(m for m in ('pandas', 'scipy', 'roadprofile.survey.work', "
        "'roadprofile.app.cli') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
