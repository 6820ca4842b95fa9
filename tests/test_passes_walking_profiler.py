"""Alignment and averaging of the bundled walking-profiler survey, against its known truth.

The generator script beside the data knows where each pass really started on the true
road, so the shifts `align` finds and the error of the average can be checked against it.
"""

import numpy as np
import pytest
from scipy import signal

import roadprofile as rp

# the waveband 0.2413 m samples carry from one grid to another: from 4 samples (about
# 1 m) up; below it lie the true road's content up to 2.83 cycles/m, which the samples
# alias (the Nyquist frequency is 2.07 cycles/m), and the cubic spline's own error
SHORTEST_M = 1.0
LONGEST_M = 5.0
EDGE_M = 10.0  # dropped at both ends of a filtered error: the filter's edge transients


@pytest.fixture(scope="module")
def survey(walking_profiler_script):
    """The truth, the bundled passes and where each pass's 0 m really lies on the truth."""
    script = walking_profiler_script
    truth = script.true_road()
    offsets = [script.walk(truth, seed)[2] for seed in script.PASS_SEEDS]
    return truth, rp.datasets.walking_profiler(), offsets


def error(profile, offset, truth):
    """The profile less the truth under its samples (`offset` [m] is where its 0 m lies)."""
    z_true = np.interp(profile.distance + offset, truth.distance, truth.elevation)
    return signal.detrend(profile.elevation - z_true, type="linear")


def band_rms(values, dx, shortest, longest):
    """RMS of `values` band-passed (zero-phase Butterworth) to wavelengths in
    [shortest, longest] m, away from the ends."""
    sos = signal.butter(4, [1 / longest, 1 / shortest], "bandpass", fs=1 / dx, output="sos")
    edge = round(EDGE_M / dx)
    return float(np.sqrt(np.mean(signal.sosfiltfilt(sos, values)[edge:-edge] ** 2)))


def test_shifts_of_the_bundled_passes_are_found_within_2_mm(survey):
    truth, passes, offsets = survey
    aligned = rp.align(passes)
    for p, offset in zip(aligned, offsets, strict=True):
        # a feature at recorded x in this pass is at x + offset on the truth, so at
        # x + offset - offsets[0] in the first pass
        assert p.meta["shift_m"] == pytest.approx(offset - offsets[0], abs=2e-3)


def test_average_is_closer_to_the_truth_than_any_pass_after_a_linear_detrend(survey):
    truth, passes, offsets = survey
    average = rp.average(passes)
    single = [np.std(error(p, off, truth)) for p, off in zip(passes, offsets, strict=True)]
    # the inclinometer drift of each pass dominates: the average of three independent ones
    assert np.std(error(average, offsets[0], truth)) < min(single)


def test_average_is_closer_to_the_truth_than_any_pass_over_the_resolved_short_waves(survey):
    truth, passes, offsets = survey
    dx = passes[0].dx
    average = rp.average(passes)

    def short_wave_error(p, offset):
        return band_rms(error(p, offset, truth), dx, SHORTEST_M, LONGEST_M)

    single = [short_wave_error(p, off) for p, off in zip(passes, offsets, strict=True)]
    # three independent sensor noises: 1/sqrt(3) of one ideally; a shift off by 2 cm
    # (or linear interpolation) leaves the average no better than the best pass
    assert short_wave_error(average, offsets[0]) < 0.8 * min(single)
