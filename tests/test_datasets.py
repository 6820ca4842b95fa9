"""The bundled walking-profiler passes: present, as documented, reproducible, useful."""

import numpy as np
import pytest

import roadprofile as rp


def test_three_passes_at_the_walking_profiler_spacing():
    passes = rp.datasets.walking_profiler()
    assert [p.name for p in passes] == ["pass_1", "pass_2", "pass_3"]
    for p in passes:
        assert p.dx == pytest.approx(0.2413, abs=1e-9)
        assert p.n == 622
        assert "mm" in str(p.meta.get("units", "")) or any("mm" in h for h in p.history)


def test_readme_says_the_data_are_synthetic():
    text = rp.datasets.walking_profiler_readme()
    assert "synthetic" in text.lower()
    assert "0.2413" in text


def test_files_are_what_the_script_makes(walking_profiler_script):
    script = walking_profiler_script
    truth = script.true_road()
    for number, (seed, p) in enumerate(
        zip(script.PASS_SEEDS, rp.datasets.walking_profiler(), strict=True), 1
    ):
        distance, elevation, _ = script.walk(truth, seed)
        np.testing.assert_allclose(p.distance, distance, atol=6e-5, err_msg=f"pass {number}")
        np.testing.assert_allclose(p.elevation, elevation, atol=6e-8, err_msg=f"pass {number}")
