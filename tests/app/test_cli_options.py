"""The command line's option choices are the library's constants, and errors keep their
parameter (`ProfileError.parameter`) through pickling and the option wording."""

import pickle

import pytest

import roadprofile as rp
from roadprofile.app.cli import ExitStatus, build_parser, main, options
from roadprofile.app.cli.wording import UsageError, error_text
from roadprofile.profile import ProfileError


def test_the_option_constants_are_the_library_s_not_copies():
    from roadprofile import io
    from roadprofile.io.assemble import GAPS, MAX_GAP
    from roadprofile.io.crg.writer import WRITTEN_FORMATS
    from roadprofile.smoothness.certification import AGGREGATES
    from roadprofile.smoothness.quartercar import IRI_SPEED_KMH

    assert set(options.FORMATS) == set(io.FORMATS) and options.FORMATS[0] == "csv"
    assert options.GAPS is GAPS and options.MAX_GAP is MAX_GAP
    assert options.CRG_DATA_FORMATS is WRITTEN_FORMATS
    assert options.AGGREGATES is AGGREGATES
    assert options.IRI_SPEED_KMH is IRI_SPEED_KMH


def _choices(command: str, option: str):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    return tuple(sub._option_string_actions[option].choices)


def test_choices_come_from_the_library():
    from roadprofile.coherence import MODELS
    from roadprofile.detrending import METHODS

    assert _choices("analyze", "--detrend") == (*METHODS, "none")
    assert _choices("synth", "--coherence") == tuple(MODELS)
    assert _choices("iri", "--format") == options.FORMATS


def test_exit_statuses_are_one_enum():
    assert [int(s) for s in ExitStatus] == [0, 1, 2, 3, 130]  # 130: Ctrl-C, 128 + SIGINT
    assert isinstance(main(["iri", "--segment", "-5", "no-such-file.csv"]), int)


def test_profile_error_keeps_its_parameter():
    error = ProfileError("segment_length: expected a positive length", parameter="segment_length")
    assert isinstance(error, ValueError)
    assert error.parameter == "segment_length"
    assert ProfileError("x").parameter is None
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is ProfileError
    assert str(copy) == str(error) and copy.parameter == "segment_length"
    with pytest.raises(TypeError):
        ProfileError("x", "segment_length", "extra", parameter=None, other=1)


def test_a_pickled_check_error_keeps_its_parameter():
    from roadprofile.checks import positive

    with pytest.raises(ProfileError) as caught:
        positive(-1, "speed_kmh", "speed in km/h")
    assert pickle.loads(pickle.dumps(caught.value)).parameter == "speed_kmh"


def test_the_option_is_named_from_the_parameter():
    error = ProfileError("segment_length: expected more", parameter="segment_length")
    assert error_text(error) == "--segment: expected more"
    assert error_text(UsageError("dx= stays as written")) == "dx= stays as written"
    # a parameter the command line has no option for keeps the library's name
    assert error_text(ProfileError("w: bad", parameter="w")) == "w: bad"


def test_a_survey_worker_error_keeps_its_parameter_across_processes():
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=1) as pool:
        future = pool.submit(rp.checks.positive, -1.0, "segment_length", "length in metres")
        with pytest.raises(ProfileError) as caught:
            future.result()
    assert caught.value.parameter == "segment_length"


def test_an_error_keeps_its_mentions_through_pickling():
    error = ProfileError("x.csv: irregular; pass dx= to resample", mentions=("dx",))
    assert ProfileError("x").mentions == ()
    copy = pickle.loads(pickle.dumps(error))
    assert copy.mentions == ("dx",) and copy.parameter is None and str(copy) == str(error)


def test_the_mentioned_keywords_are_named_as_options():
    error = ProfileError("x.csv: irregular; pass dx= (e.g. dx=0.25) to resample", mentions=("dx",))
    assert error_text(error) == "x.csv: irregular; use --dx (e.g. --dx 0.25) to resample"
    error = ProfileError(
        "segment_length: 9 m is too long; omit segment_length",
        parameter="segment_length",
        mentions=("segment_length",),
    )
    assert error_text(error) == "--segment: 9 m is too long; omit --segment"
    # a value told, not an option to give; and a keyword not mentioned stays as written
    told = ProfileError("a.csv: dx=0.25 m; pass format=", mentions=("dx",))
    assert error_text(told) == "a.csv: dx=0.25 m; pass format="


def test_a_leading_name_is_worded_from_the_parameter_only():
    assert error_text(ProfileError("segment_length: bad")) == "segment_length: bad"
    assert error_text(ProfileError("dx: bad", parameter="dx")) == "--dx: bad"


def test_the_errors_of_an_unconverted_module_keep_the_regex_wording():
    from roadprofile.app.cli import wording

    assert "roadprofile.passes" in wording.UNCONVERTED
    namespace = {"ProfileError": ProfileError, "__name__": "roadprofile.passes"}
    exec("def fail():\n    raise ProfileError('max_shift: expected max_shift=0.5')", namespace)
    with pytest.raises(ProfileError) as caught:
        namespace["fail"]()
    assert error_text(caught.value) == "--max-shift: expected --max-shift 0.5"


def _warned_in(module: str, message: str) -> str:
    """What the command line shows of a warning issued in `module`."""
    import warnings

    from roadprofile.app.cli.wording import warning_text

    shown = []

    def show(message, category, filename, lineno, file=None, line=None):
        shown.append(warning_text(message))

    namespace = {"warnings": warnings, "__name__": module}
    exec(f"def warn():\n    warnings.warn({message!r}, stacklevel=2)", namespace)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = show
        namespace["warn"]()
    return shown[0]


def test_only_the_warnings_of_unconverted_modules_are_reworded():
    message = "passes: peaks beyond max_shift=±0.5 m (raise max_shift)"
    assert _warned_in("roadprofile.passes", message) == (
        "passes: peaks beyond --max-shift ±0.5 m (raise --max-shift)"
    )
    assert _warned_in("roadprofile.synthesis.harmonics", message) == message
