"""Each processing step is recorded by one mechanism: the function, its arguments, the version."""

import inspect
import json
import pickle
import warnings

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.processing import Step, _Binding, earlier, records
from roadprofile.smoothness.iri import iri_filter
from roadprofile.smoothness.profilograph import trace
from roadprofile.smoothness.ridenumber import rn_filter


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


# -- every public function that makes profiles records its steps ---------------------------


def _quiet(call, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # short synthetic roads: the band is cut, as meant
        return call(*args, **kwargs)


def _profiles(result):
    if isinstance(result, dict):
        return list(result.values())
    return list(result) if isinstance(result, list | tuple) else [result]


@pytest.fixture
def csv_file(tmp_path, road):
    path = tmp_path / "road.csv"
    rp.write(road, path)
    return path


# name the step records, the call, the arguments it must show, the profile it took (if any)
CASES = {
    "roadprofile.read": (lambda f, r: (rp.read, (f,), {"gaps": "error"}), {"path", "gaps"}),
    "roadprofile.read_channels": (lambda f, r: (rp.read_channels, (f,), {}), {"path", "dx"}),
    "roadprofile.synthesize": (
        lambda f, r: (rp.synthesize, ("B",), {"length": 60.0, "dx": 0.25, "seed": 3}),
        {"road_class", "length", "dx", "seed", "method"},
    ),
    "roadprofile.synthesize_tracks": (
        lambda f, r: (rp.synthesize_tracks, ("C",), {"length": 60.0, "dx": 0.25, "seed": 4}),
        {"road_class", "length", "dx", "seed", "track_width"},
    ),
    "roadprofile.synthesize_sections": (
        lambda f, r: (
            rp.synthesize_sections,
            ([("A", 40.0), ("C", 40.0)],),
            {"dx": 0.25, "seed": 5},
        ),
        {"sections", "dx", "seed", "transition"},
    ),
    "roadprofile.add_event": (
        lambda f, r: (rp.add_event, (r, "haversine"), {"at": 50.0, "height": 0.01, "length": 2.0}),
        {"shape", "at", "height", "length"},
    ),
    "roadprofile.Profile.segment": (
        lambda f, r: (rp.Profile.segment, (r, 10.0, 60.0), {}),
        {"start", "stop"},
    ),
    "roadprofile.Profile.resample": (lambda f, r: (rp.Profile.resample, (r, 0.5), {}), {"dx"}),
    "roadprofile.smoothness.iri.iri_filter": (lambda f, r: (iri_filter, (r,), {}), {"speed_kmh"}),
    "roadprofile.smoothness.ridenumber.rn_filter": (
        lambda f, r: (rn_filter, (r,), {"speed_kmh": 60.0}),
        {"speed_kmh", "car", "base_length"},
    ),
    "roadprofile.smoothness.profilograph.trace": (lambda f, r: (trace, (r,), {}), {"wheels"}),
}


@pytest.mark.parametrize("public", sorted(CASES))
def test_each_function_records_its_step_with_its_arguments_and_the_text_it_had(
    public, csv_file, road
):
    make, shown_names = CASES[public]
    function, args, kwargs = make(csv_file, rp.detrend(road))  # a step to inherit
    recorded = _profiles(_quiet(function, *args, **kwargs))
    plain = _profiles(_quiet(function.__wrapped__, *args, **kwargs))  # as before: no record
    took = [a for a in args if isinstance(a, rp.Profile)]
    inherited = len(took[0].history) if took else 0
    assert len(recorded) == len(plain) >= 1
    for made, before in zip(recorded, plain, strict=True):
        # the text is exactly what the function wrote before it recorded steps
        assert tuple(map(str, made.history)) == before.history
        assert all(type(entry) is str for entry in before.history[inherited:])
        new = made.history[inherited:]
        assert new
        for step in new:
            assert isinstance(step, Step)
            assert step.function == public
            assert step.version == rp.__version__
            assert shown_names <= set(step.arguments)
            # the profile it took (``self`` too) is inherited, not an argument
            assert not any(value.startswith("<Profile") for value in step.arguments.values())
        if took:  # the steps it came with keep their own record
            assert made.history[:inherited] == took[0].history
            assert [s.function for s in made.history[:inherited]] == [
                getattr(s, "function", None) for s in took[0].history
            ]


def test_a_method_records_its_name_and_arguments_not_self(road):
    step = road.segment(5.0, 50.0).history[-1]
    assert step.function == "roadprofile.Profile.segment"
    assert dict(step.arguments) == {"start": "5.0", "stop": "50.0"}
    assert (
        step.describe() == f"roadprofile {rp.__version__}: Profile.segment(start=5.0, stop=50.0)"
    )
    bands = rp.psd(road, segment_length=50.0).octave(1)
    assert bands.history[-1].function == "roadprofile.Spectrum.octave"
    assert dict(bands.history[-1].arguments) == {"fraction": "1"}


def test_a_chain_of_steps_keeps_each_step_its_own_record(road):
    made = iri_filter(rp.detrend(road).segment(10.0, 90.0).resample(0.5), speed_kmh=50.0)
    assert [step.function for step in made.history] == [
        "roadprofile.detrend",
        "roadprofile.Profile.segment",
        "roadprofile.Profile.resample",
        "roadprofile.smoothness.iri.iri_filter",
    ]
    assert made.history[-1].arguments["speed_kmh"] == "50.0"
    assert made.history[1].arguments["stop"] == "90.0"


def test_a_step_made_by_hand_stays_plain_text():
    hand = rp.Profile(np.arange(200) * 1e-3, 0.25, history=["levelled by the operator"])
    segment = hand.segment(1.0, 20.0)
    assert type(segment.history[0]) is str and segment.history[0] == "levelled by the operator"
    assert isinstance(segment.history[1], Step)


def test_a_history_read_back_from_a_file_is_of_earlier_steps_not_of_read(tmp_path, road):
    made = rp.detrend(road.segment(0.0, 80.0))
    for suffix in ("csv", "erd", "crg"):
        path = tmp_path / f"made.{suffix}"
        rp.write(made, path)
        back = rp.read(path)
        n = len(made.history)
        assert tuple(map(str, back.history[:n])) == made.history  # the text as written
        for step in back.history[:n]:
            assert isinstance(step, Step)
            assert (step.function, dict(step.arguments), step.version) == ("", {}, "")
            assert step.describe() == str(step)
        assert back.history[n] == f"read {suffix} file made.{suffix}"
        for step in back.history[n:]:
            assert step.function == "roadprofile.read"
            shown_path = step.arguments["path"]
            assert shown_path.endswith(f"made.{suffix}')") and len(shown_path) <= 60
            assert shown_path == repr(path) or "..." in shown_path


def test_earlier_makes_plain_text_steps_without_a_function():
    steps = earlier(["one", Step("two", "roadprofile.detrend")])
    assert steps == ("one", "two")
    assert [s.function for s in steps] == ["", "roadprofile.detrend"]


def test_read_passes_leaves_each_step_to_the_read_of_its_file(tmp_path, road):
    for i in (1, 2):
        rp.write(road.segment(0.0, 50.0 + i), tmp_path / f"pass_{i}.csv")
    passes = rp.read_passes(tmp_path, units="m")
    for i, p in enumerate(passes, start=1):
        step = p.history[-1]
        assert step == f"read csv file pass_{i}.csv"
        assert step.function == "roadprofile.read"
        assert step.arguments["path"].endswith(f"pass_{i}.csv')")
        assert step.arguments["units"] == "'m'"


def test_read_channels_records_every_channel(tmp_path, road):
    path = tmp_path / "two.erd"
    rp.write([road.with_history(()), rp.detrend(road).with_history(())], path)
    tracks = rp.read_channels(path)
    assert len(tracks) == 2
    for track in tracks.values():
        assert {step.function for step in track.history} == {"roadprofile.read_channels"}


def test_recording_neither_copies_nor_checks_the_samples_again(road):
    made = []

    @records("roadprofile.levelled")
    def levelled(profile):
        made.append(profile.derive(step="levelled"))  # the same samples, shared read-only
        return made[-1]

    recorded = levelled(road)
    assert recorded.history[-1].function == "roadprofile.levelled"
    assert recorded.elevation is made[0].elevation is road.elevation
    again = recorded.with_history(("x",))
    assert again.elevation is recorded.elevation and again.meta is recorded.meta
    assert again.history == ("x",)


def test_the_binding_read_once_gives_what_inspect_binds():
    def f(a, b=2, /, c=3, *rest, d, e=5, **more):
        return None

    signature = inspect.signature(f)
    binding = _Binding(signature)
    calls = [
        ((1,), {"d": 4}),
        ((1, 7, 8, 9, 10), {"d": 4, "x": 11}),
        ((1,), {"c": 6, "d": 4, "e": 0, "y": 1}),
    ]
    for args, kwargs in calls:
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        expected = []
        for name, value in bound.arguments.items():
            if signature.parameters[name].kind is inspect.Parameter.VAR_KEYWORD:
                expected.extend(value.items())
            else:
                expected.append((name, value))
        assert binding.values(args, kwargs) == expected


def test_a_warning_of_a_recorded_function_names_its_caller():
    with pytest.warns(UserWarning, match="the band") as caught:
        rp.synthesize("B", length=20.0, dx=0.5, seed=1)
    assert caught[0].filename == __file__


def test_recording_a_read_imports_nothing_more(csv_file):
    # a fresh process (a survey's worker, the benchmark's reads) pays for what it imports
    import subprocess
    import sys

    code = (
        "import sys, roadprofile as rp; p = rp.read(sys.argv[1]); "
        "assert p.history[-1].function == 'roadprofile.read'; "
        "print(sorted(m for m in ('roadprofile.spectrum', 'scipy') if m in sys.modules))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(csv_file)], capture_output=True, text=True, check=True
    )
    assert done.stdout.strip() == "[]"


def test_align_and_average_record_their_steps_and_keep_the_reads():
    passes = rp.datasets.walking_profiler()
    aligned = rp.align(passes)
    assert aligned[1].history[0].function == "roadprofile.read"  # the pass's own read
    step = aligned[1].history[-1]
    assert step.function == "roadprofile.align" and step.arguments["max_shift"] == "2.0"
    average = rp.average(passes)
    assert {s.function for s in average.history} == {"roadprofile.average"}
    assert average.history[-1].startswith("average of 3 passes (aligned)")
