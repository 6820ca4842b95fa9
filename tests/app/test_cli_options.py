"""The command line's option choices are the library's constants, and errors keep their
parameter (`ProfileError.parameter`) through pickling and the option wording."""

import pickle

import pytest

import roadprofile as rp
from roadprofile.app.cli import ExitStatus, build_parser, main, options
from roadprofile.app.cli.wording import UsageError, error_text
from roadprofile.profile import ProfileError


def test_copied_constants_are_the_library_s():
    from roadprofile import io
    from roadprofile.io.assemble import GAPS
    from roadprofile.io.crg import WRITTEN_FORMATS
    from roadprofile.smoothness.certification import AGGREGATES
    from roadprofile.smoothness.quartercar import IRI_SPEED_KMH

    assert set(options.FORMATS) == set(io.FORMATS) and options.FORMATS[0] == "csv"
    assert options.GAPS == GAPS and options.MAX_GAP == io.MAX_GAP
    assert options.CRG_DATA_FORMATS == tuple(WRITTEN_FORMATS)
    assert options.AGGREGATES == tuple(AGGREGATES)
    assert options.IRI_SPEED_KMH == IRI_SPEED_KMH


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
    assert [int(s) for s in ExitStatus] == [0, 1, 2, 3]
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
