"""examples/reproduce_paper.py run as a user runs it: its figures, statistics and verdicts."""

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import PAPER_FIGURES as FIGURES

SCRIPT = Path(__file__).resolve().parents[1] / "examples" / "reproduce_paper.py"
SPEEDS = (20, 40, 60, 80, 100, 120)
VERDICTS = ("below warning", "warning", "intervention")
# ISO 2631-1:1997 C.2.3 on aw: warning from 0.315 m/s^2, intervention where "uncomfortable"
# begins, the geometric mean of the printed overlap 0.8-1.0 m/s^2
ISO_LIMITS = (0.315, math.sqrt(0.8 * 1.0))
PEAK_FACTOR = 3.0  # the script's documented peak factor on the same limits

pytestmark = pytest.mark.skipif(not SCRIPT.exists(), reason=f"{SCRIPT} is absent")


def run(cwd, *args):
    done = subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.fixture(scope="module")
def class_a(tmp_path_factory):
    """A short synthetic class A road, run from its own directory."""
    cwd = tmp_path_factory.mktemp("class_a")
    return cwd, run(cwd, "--class", "A", "--length", "200")


def verdict_rows(stdout):
    """speed -> (aw, verdict on aw, peak, verdict on peak) from the printed table."""
    ANY = "|".join(VERDICTS)  # noqa: N806
    pattern = re.compile(
        rf"^\s*(\d+)\s+([\d.]+)\s+.+?\s+({ANY})\s+([\d.]+)\s+({ANY})\s+({ANY}|-)\s*$"
    )
    rows = {}
    for line in stdout.splitlines():
        match = pattern.match(line)
        if match:
            speed, aw, on_aw, peak, on_peak, _ = match.groups()
            rows[int(speed)] = (float(aw), on_aw, float(peak), on_peak)
    return rows


def expected_verdict(value, warning, intervention):
    return VERDICTS[int(value >= warning) + int(value >= intervention)]


def test_it_writes_the_six_figures_into_the_current_directory(class_a):
    from matplotlib import image

    cwd, _ = class_a
    for name in FIGURES:
        path = cwd / name
        assert path.is_file(), name
        pixels = image.imread(path)
        assert pixels.ndim == 3 and min(pixels.shape[:2]) > 200, name
        assert pixels.std() > 0.01, f"{name} is blank"


def test_the_verdict_table_lists_the_six_speeds_with_both_verdicts(class_a):
    _, stdout = class_a
    rows = verdict_rows(stdout)
    assert sorted(rows) == list(SPEEDS)


def test_the_verdicts_follow_the_printed_limits(class_a):
    _, stdout = class_a
    warning, intervention = ISO_LIMITS
    for speed, (aw, on_aw, peak, on_peak) in verdict_rows(stdout).items():
        # three decimals printed: skip a value that rounds onto a limit
        if min(abs(aw - limit) for limit in ISO_LIMITS) > 1e-3:
            assert on_aw == expected_verdict(aw, warning, intervention), speed
        limits = [PEAK_FACTOR * limit for limit in ISO_LIMITS]
        if min(abs(peak - limit) for limit in limits) > 1e-3:
            assert on_peak == expected_verdict(peak, *limits), speed
    assert "0.315" in stdout and "0.894" in stdout and "0.945" in stdout


def test_the_statistics_show_sturges_groups_of_the_sample_count(class_a):
    _, stdout = class_a
    n = int(re.search(r"N \(samples\)\s+(\d+)", stdout).group(1))
    groups = int(re.search(r"Sturges groups\s+(\d+)", stdout).group(1))
    # a 200 m road at the default 0.05 m spacing
    assert n == 4001
    assert groups == math.ceil(1 + 3.32 * math.log10(n))
    for name in ("mean", "std", "skewness"):
        assert re.search(rf"^{name} .*\d", stdout, flags=re.MULTILINE), name


def test_a_class_a_road_is_classified_a(class_a):
    _, stdout = class_a
    assert re.search(r"ISO 8608: class A\b", stdout)


def test_the_bundled_passes_run_into_an_outdir_at_chosen_speeds(tmp_path):
    stdout = run(tmp_path, "--length", "60", "--speeds", "30", "90", "--outdir", "figures")
    assert "walking-profiler" in stdout
    assert sorted(verdict_rows(stdout)) == [30, 90]
    for name in FIGURES:
        assert (tmp_path / "figures" / name).is_file(), name
    assert not list(tmp_path.glob("*.png"))


def test_a_road_shorter_than_the_car_fails_with_one_line(tmp_path):
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--class", "A", "--length", "1"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert done.stderr.startswith("reproduce_paper:") and done.stderr.count("\n") == 1
