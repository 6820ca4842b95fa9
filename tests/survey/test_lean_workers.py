"""The fork server of the ``roadprofile`` command's survey workers imports pandas without
pyarrow (`roadprofile.lean_pandas`), and every fork server of the survey imports scipy
without numpy's unused submodules (`roadprofile.lean_scipy`): the command's tables of every
format are exactly those of its own process, and a script's pool keeps pandas as the
script has it (issue 19)."""

import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp

from .roads import two_tracks

SRC = Path(__file__).resolve().parents[2] / "src"

pytestmark = pytest.mark.skipif(
    "forkserver" not in multiprocessing.get_all_start_methods(), reason="no fork server here"
)

#: in a fresh interpreter: a survey pool's worker's pandas and pyarrow, the fork server
#: started by the command's way (argv[1] "command") or by a script's `rp.survey`
IN_A_WORKER = """
import sys
from roadprofile.survey import pool, startup
if sys.argv[1] == "command":
    startup.start_command_workers()
with pool.new_pool(1) as workers:
    found = workers.submit(eval, "[m in __import__('sys').modules for m in "
                           "('pandas', 'pyarrow', 'numpy.f2py')]"
                           " + [__import__('pandas').Series(['a']).dtype.storage]").result()
print(found)
"""


def _python(*args: str) -> str:
    done = subprocess.run(
        [sys.executable, "-W", "error", *args],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(SRC)),
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_pandas_is_imported_without_pyarrow_which_is_importable_afterwards():
    found = _python(
        "-c",
        "import sys, roadprofile.lean_pandas, pandas as pd\n"
        "print('pyarrow' in sys.modules, pd.Series(['a']).dtype.storage)\n"
        "import pyarrow\n"
        "parsed = pd.read_csv(__import__('io').StringIO('x,y\\n1.5,a\\n'))\n"
        "print(parsed['x'].dtype, parsed['y'].dtype.storage)\n",
    )
    assert found.splitlines() == ["False python", "float64 python"]


def test_the_commands_workers_parse_without_pyarrow_and_a_scripts_keep_it():
    pytest.importorskip("pyarrow", reason="pyarrow (the parquet extra) is not installed")
    command = _python("-c", IN_A_WORKER, "command").strip()
    script = _python("-c", IN_A_WORKER, "script").strip()
    assert command == "[True, False, False, 'python']"
    assert script == "[True, True, False, 'pyarrow']"


def test_every_format_gives_the_commands_own_table_through_its_workers(tmp_path):
    left, right = two_tracks(420.0, 7)
    paths = [tmp_path / "road.erd", tmp_path / "road.csv", tmp_path / "road.crg"]
    for path in paths:
        offsets = {"v": (0.75, -0.75)} if path.suffix == ".crg" else {}
        rp.write([left, right], path, **offsets)
    # a CSV with a text column beside the elevations: an error row whose message quotes the
    # text pandas parsed
    noted = tmp_path / "noted.csv"
    frame = pd.DataFrame(
        {"distance_m": left.distance, "LEFT": left.elevation, "RIGHT": right.elevation,
         "note": np.where(np.arange(len(left)) % 7 == 0, "joint", "")}
    )
    frame.to_csv(noted, index=False)
    broken = tmp_path / "broken.erd"
    broken.write_text("ERD not a profile\n1,2,x\n")  # an error row, from each process
    sources = [str(p) for p in (*paths, noted, broken)]
    tables = {}
    for workers in ("1", "2"):
        out = tmp_path / f"table-{workers}.csv"
        done = subprocess.run(
            [sys.executable, "-m", "roadprofile", "survey", *sources, "-o", str(out),
             "--workers", workers, "--segment", "100", "--class-window", "400"],
            capture_output=True,
            text=True,
            env=dict(os.environ, PYTHONPATH=str(SRC)),
            timeout=300,
        )
        assert done.returncode == 3, done.stderr  # some files failed: their error rows
        tables[workers] = out.read_bytes()
    assert tables["2"] == tables["1"]
    table = pd.read_csv(tmp_path / "table-1.csv")
    errors = table.set_index("source")["error"].dropna()
    assert sorted(errors.index) == sorted([str(noted), str(broken)])
    assert "'joint' in note" in errors[str(noted)]
    assert set(table["source"]) == set(sources)
