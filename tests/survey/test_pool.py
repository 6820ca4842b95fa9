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
    modules = ("scipy.special", "pandas", "roadprofile.survey.work", "roadprofile.iso8608")
    assert set(modules) <= set(WORKER_MODULES)
    with new_pool(2) as pool:
        found = pool.submit(eval, IMPORTED.format(modules=modules)).result()
    assert found == [True] * len(modules)


def test_a_worker_has_not_imported_numpys_submodules_scipy_would_import_unused():
    """`roadprofile.lean_scipy`: numpy's Fortran wrapper generator and test helpers, which
    scipy's array-API layer imports and no survey uses, are not in the fork server's
    workers (tests/test_lean_scipy.py)."""
    modules = ("numpy.f2py", "numpy.testing", "scipy.special")
    with new_pool(1) as pool:
        found = pool.submit(eval, IMPORTED.format(modules=modules)).result()
    assert found == [False, False, True]


#: run in a fresh interpreter: import WORKER_MODULES, survey a file, print what it added
SURVEY_ONE_FILE = """
import importlib, json, sys
from roadprofile.survey.startup import WORKER_MODULES
for name in WORKER_MODULES:
    importlib.import_module(name)
before = set(sys.modules)
from roadprofile.survey.work import survey_file
options = {"segment_length": 100.0, "class_window": 1000.0, "read_options": {},
           "source": "road", "start_m": 0.0, "channels": None, "section": None,
           "lane": None, "direction": None, "exclusions": None, "exclusions_from": None}
rows = survey_file(sys.argv[1], options)
added = sorted(set(sys.modules) - before)
print(json.dumps({"error": rows[0].get("error"), "rows": len(rows), "added": added,
                  "signal": "scipy.signal" in sys.modules, "stats": "scipy.stats" in sys.modules}))
"""


def test_surveying_a_file_imports_nothing_the_workers_did_not_preload(tmp_path):
    """Every module a file's survey needs is in WORKER_MODULES (else each worker would import
    it on its first file), and neither scipy.signal nor scipy.stats is needed at all: they
    were most of the workers' start (issue 19)."""
    import json
    import subprocess
    import sys

    import numpy as np

    import roadprofile as rp

    rng = np.random.default_rng(3)
    left = rp.Profile(np.cumsum(rng.standard_normal(8001)) * 1e-3, dx=0.25, name="LEFT")
    right = rp.Profile(np.cumsum(rng.standard_normal(8001)) * 1e-3, dx=0.25, name="RIGHT")
    path = tmp_path / "road.erd"
    rp.write([left, right], path)
    done = subprocess.run(
        [sys.executable, "-c", SURVEY_ONE_FILE, str(path)],
        capture_output=True,
        text=True,
        check=True,
    )
    found = json.loads(done.stdout.strip().splitlines()[-1])
    assert found["error"] is None and found["rows"] == 2 * 20
    assert not found["signal"] and not found["stats"]
    heavy = ("numpy", "pandas", "scipy", "pyarrow", "roadprofile", "statsmodels")
    assert [m for m in found["added"] if m.split(".")[0] in heavy] == []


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
    monkeypatch.setattr(startup, "start_command_workers", lambda: started.append(True))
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


#: run in a fresh interpreter (its own fork server): a worker's BLAS settings and OpenBLAS's
#: threads (numpy's wheels' BLAS), and this process's environment after the pool started
BLAS_THREADS = """
import json, os
from roadprofile.survey.pool import new_pool

KEYS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")
# evaluated in the worker (a builtin call: nothing of this script is pickled); numpy is
# preloaded there, so its BLAS started with the fork server's environment
IN_WORKER = (
    "(__import__('numpy'), {k: __import__('os').environ.get(k) for k in %r}, "
    "int([l.split()[1] for l in open('/proc/self/status') if l.startswith('Threads')][0]))"
    "[1:]" % (KEYS,)
)
with new_pool(1) as pool:
    env, count = pool.submit(eval, IN_WORKER).result()
mine = {key: os.environ.get(key) for key in KEYS}
print(json.dumps([env, count, mine]))
"""


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux's /proc")
@pytest.mark.parametrize("given", [None, "2"])
def test_the_workers_run_one_blas_thread_unless_the_user_says_otherwise(given):
    # the pool's processes are the parallelism: a BLAS thread pool beside them contends for
    # the same cores (roadprofile.workers.ONE_BLAS_THREAD); the command's own environment
    # is left as it was, and a setting of the user's is kept
    import json
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    done = subprocess.run(
        [sys.executable, "-c", BLAS_THREADS], capture_output=True, text=True, env=env
    )
    assert done.returncode == 0, done.stderr
    workers_env, count, mine = json.loads(done.stdout.splitlines()[-1])
    expected = "1" if given is None else given
    assert workers_env["OPENBLAS_NUM_THREADS"] == expected
    assert workers_env["MKL_NUM_THREADS"] == workers_env["OMP_NUM_THREADS"] == "1"
    assert mine == dict.fromkeys(workers_env, None) | {"OPENBLAS_NUM_THREADS": given}
    if given is None:  # the worker's threads: its own, the watchdog's, no BLAS pool
        assert count <= 2


#: run in a fresh interpreter: ``roadprofile survey`` on a pool, noting at its first task
#: handed to a worker whether this process had imported pandas
FIRST_TASK = """
import concurrent.futures.process as process, sys
from roadprofile.command import main
submit = process.ProcessPoolExecutor.submit
seen = []
def noted(self, *args, **kwargs):
    seen.append("pandas" in sys.modules)
    return submit(self, *args, **kwargs)
process.ProcessPoolExecutor.submit = noted
sys.argv = ["roadprofile", "survey", *sys.argv[1:]]
try:
    main()
except SystemExit as exit:
    print("exit", exit.code, file=sys.stderr)
print("pandas at the first task:", seen[0], "tasks:", len(seen))
"""


def test_the_command_hands_out_the_files_before_it_imports_pandas(tmp_path):
    """The workers' fork server is ready before the command could import pandas (0.3-0.5
    s): the command hands them their files first, then imports the table's pandas while
    they survey (issue 19)."""
    import subprocess
    import sys

    import numpy as np
    import pandas as pd

    import roadprofile as rp

    rng = np.random.default_rng(5)
    for k in range(3):
        tracks = [
            rp.Profile(np.cumsum(rng.standard_normal(1601)) * 1e-3, dx=0.25, name=name)
            for name in ("LEFT", "RIGHT")
        ]
        rp.write(tracks, tmp_path / f"run_{k}.erd")
    table = tmp_path / "table.csv"
    done = subprocess.run(
        [sys.executable, "-c", FIRST_TASK, str(tmp_path), "-o", str(table), "--workers", "2"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "pandas at the first task: False tasks: 3"
    written = pd.read_csv(table)
    assert written["error"].isna().all() and written["source"].nunique() == 3
