"""Each processing step is recorded by one mechanism: the function, its arguments, the version."""

import json
import pickle

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.processing import Step, records


@pytest.fixture
def road():
    x = np.arange(400) * 0.25
    return rp.Profile(0.01 * np.sin(2 * np.pi * x / 7.0) + 1e-4 * x, 0.25, name="sine")


def test_a_detrend_step_names_the_function_its_arguments_and_the_version(road):
    step = rp.detrend(road, "poly", order=2).history[-1]
    assert isinstance(step, Step) and isinstance(step, str)
    assert step.function == "roadprofile.detrend"
    assert dict(step.arguments) == {"method": "'poly'", "order": "2"}
    assert step.version == rp.__version__
    assert step.describe() == f"roadprofile {rp.__version__}: detrend(method='poly', order=2)"
    assert step.startswith("detrend poly: least-squares polynomial of order 2 removed")


def test_the_text_of_a_step_is_what_the_history_showed_before():
    # the same words as Profile.derive records, so reports and JSON are unchanged
    road = rp.Profile([0.0, 1.0, 2.0, 3.0], 1.0)
    step = rp.detrend(road).history[-1]
    assert str(step) == step and json.loads(json.dumps([step])) == [str(step)]
    assert "slope 1 m/m" in step


def test_the_steps_a_profile_came_with_keep_their_own_record(road):
    twice = rp.detrend(rp.detrend(road, "poly", order=3), "linear")
    first, second = twice.history
    assert dict(first.arguments) == {"method": "'poly'", "order": "3"}
    assert dict(second.arguments) == {"method": "'linear'"}


def test_a_spectrum_keeps_the_history_of_its_profile(road):
    detrended = rp.detrend(road)
    spectrum = rp.psd(detrended, segment_length=50.0)
    assert spectrum.history[:-1] == detrended.history
    step = spectrum.history[-1]
    assert step.function == "roadprofile.psd"
    assert step.arguments["segment_length"] == "50.0"
    assert step.arguments["method"] == "'welch'"  # defaults are recorded too
    bands = spectrum.octave(3)
    assert bands.history[:-1] == spectrum.history
    assert "1/3 octave" in bands.history[-1]


def test_a_step_is_read_only_and_survives_pickling(road):
    step = rp.detrend(road).history[-1]
    with pytest.raises(AttributeError):
        step.function = "something else"
    again = pickle.loads(pickle.dumps(step))
    assert again == step and again.describe() == step.describe()


def test_the_samples_are_not_copied_to_record_a_step(road):
    detrended = rp.detrend(road)
    restamped = detrended.with_history(detrended.history)
    assert np.shares_memory(restamped.elevation, detrended.elevation)


def test_records_leaves_a_result_without_history_as_it_is():
    @records("roadprofile.answer")
    def answer(x, *, scale=2):
        return x * scale

    assert answer(21) == 42
