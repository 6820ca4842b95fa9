"""The survey workers' fork server imports pandas without pyarrow (`roadprofile.lean_pandas`)
and scipy without numpy's unused submodules (`roadprofile.lean_scipy`): the tables of every
format are exactly those of the survey's own process, whose pandas keeps pyarrow (issue 19)."""

import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile.survey.pool import new_pool

from .roads import two_tracks

SRC = Path(__file__).resolve().parents[2] / "src"

needs_fork_server = pytest.mark.skipif(
    "forkserver" not in multiprocessing.get_all_start_methods(), reason="no fork server here"
)

#: what a worker's pandas and pyarrow are (a builtin: imports nothing)
PANDAS_HERE = (
    "[m in __import__('sys').modules for m in ('pandas', 'pyarrow')]"
    " + [__import__('pandas').Series(['a']).dtype.storage]"
)


def test_pandas_is_imported_without_pyarrow_which_is_importable_afterwards():
    done = subprocess.run(
        [
            sys.executable,
            "-W",
            "error",
            "-c",
            "import sys, roadprofile.lean_pandas, pandas as pd\n"
            "print('pyarrow' in sys.modules, pd.Series(['a']).dtype.storage)\n"
            "import pyarrow\n"
            "parsed = pd.read_csv(__import__('io').StringIO('x,y\\n1.5,a\\n'))\n"
            "print(parsed['x'].dtype, parsed['y'].dtype.storage)\n",
        ],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(SRC)),
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["False python", "float64 python"]


@needs_fork_server
def test_a_worker_parses_with_pandas_without_pyarrow_and_this_process_keeps_it():
    pytest.importorskip("pyarrow", reason="pyarrow (the parquet extra) is not installed")
    with new_pool(1) as pool:
        found = pool.submit(eval, PANDAS_HERE).result()
    assert found == [True, False, "python"]
    assert pd.Series(["a"]).dtype.storage == "pyarrow"  # this process's pandas: as ever


@needs_fork_server
def test_every_format_gives_the_in_process_table_through_the_workers(tmp_path):
    left, right = two_tracks(420.0, 7)
    paths = [tmp_path / "road.erd", tmp_path / "road.csv", tmp_path / "road.crg"]
    for path in paths:
        offsets = {"v": (0.75, -0.75)} if path.suffix == ".crg" else {}
        rp.write([left, right], path, **offsets)
    # a CSV with a text column beside the elevations: an error row whose message quotes the
    # text pandas parsed
    text = tmp_path / "noted.csv"
    frame = pd.DataFrame(
        {"distance_m": left.distance, "LEFT": left.elevation, "RIGHT": right.elevation,
         "note": np.where(np.arange(len(left)) % 7 == 0, "joint", "")}
    )
    frame.to_csv(text, index=False)
    broken = tmp_path / "broken.erd"
    broken.write_text("ERD not a profile\n1,2,x\n")  # an error row, from each process
    sources = [*paths, text, broken]
    options = {"segment_length": 100.0, "class_window": 400.0}
    alone = rp.survey(sources, workers=1, **options)
    errors = alone.set_index("source")["error"].dropna()
    assert sorted(errors.index) == sorted([str(text), str(broken)])
    assert "'joint' in note" in errors[str(text)]
    assert set(alone["source"]) == {str(p) for p in sources}
    pd.testing.assert_frame_equal(rp.survey(sources, workers=2, **options), alone)
