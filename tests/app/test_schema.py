"""One JSON schema for every subcommand: each output validates, every quantity names its unit."""

import json
from pathlib import Path

import pytest

jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is a test dependency")

import roadprofile as rp  # noqa: E402
from roadprofile.app import documents  # noqa: E402


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("schema")
    road = rp.synthesize("C", length=300, dx=0.1, seed=3)
    path = folder / "road.csv"
    rp.write(road, path)
    return folder, path


def output(cli, *argv):
    code, out, err = cli(*argv)
    assert code == 0, err
    return json.loads(out)


def commands(folder, path):
    return {
        "analyze": ["analyze", "--json"],
        "analyze one file": ["analyze", str(path), "--json"],
        "analyze poly": ["analyze", "--detrend", "poly", "--order", "3", "--json"],
        "analyze --report": [
            "analyze", "--json", "--report", str(folder / "a.html"), "--speeds", "60",
        ],
        "report": ["report", "-o", str(folder / "r.html"), "--speeds", "40,80", "--json"],
        "synth": [
            "synth", "--class", "B", "--length", "100", "--dx", "0.1", "-o",
            str(folder / "s.erd"), "--json",
        ],
        "classify": ["classify", str(path), str(path), "--fit-w", "--json"],
        "iri": ["iri", str(path), "--segment", "100", "--json"],
        "ride": ["ride", "--class", "A", "--length", "200", "--speeds", "60", "--json"],
        "iri two tracks us": [
            "iri", str(rp.datasets.two_track_path()), "--missing", "-9999", "--gaps",
            "interpolate", "--segment", "250", "--units", "us", "--json",
        ],
        "smoothness": ["smoothness", "--json"],
        "survey": [
            "survey", str(path), str(rp.datasets.two_track_path()), "--missing", "-9999",
            "--gaps", "interpolate", "--workers", "1", "-o", str(folder / "net.csv"), "--json",
        ],
        "survey us": [
            "survey", str(rp.datasets.two_track_path()), "--missing", "-9999", "--gaps",
            "interpolate", "--workers", "1", "-o", str(folder / "us.csv"), "--units", "us",
            "--json",
        ],
        "analyze two tracks": [
            "analyze", str(rp.datasets.two_track_path()), "--missing", "-9999", "--gaps",
            "interpolate", "--json",
        ],
        "smoothness us": ["smoothness", "--units", "us", "--json"],
        "iri exclusions": [
            "iri", str(path), "--segment", "100", "--exclude", "120-150:bridge", "--json",
        ],
        "iri two tracks exclusions us": [
            "iri", str(rp.datasets.two_track_path()), "--missing", "-9999", "--gaps",
            "interpolate", "--segment", "250", "--units", "us", "--exclude",
            "0.1mi-0.2mi:rail crossing", "--json",
        ],
        "smoothness exclusions us": [
            "smoothness", "--units", "us", "--exclude", "500-600:bridge", "--json",
        ],
        "analyze exclusions": [
            "analyze", str(path), "--exclude", "120-150:bridge", "--json",
        ],
        "report exclusions": [
            "report", str(path), "-o", str(folder / "x.html"), "--speeds", "60",
            "--exclude", "120-150:bridge", "--exclude", "200-201:rail", "--json",
        ],
        "analyze two tracks exclusions": [
            "analyze", str(rp.datasets.two_track_path()), "--missing", "-9999", "--gaps",
            "interpolate", "--exclude", "100-150:bridge", "--json",
        ],
        "grind": ["grind", str(path), "--threshold", "12 m/km", "--json"],
        "grind us": [
            "grind", str(path), "--threshold", "760 in/mi", "--units", "us", "-o",
            str(folder / "ground.csv"), "--json",
        ],
        "certify": ["certify", *[str(path)] * 5, "--reference", str(path), "--json"],
        "faulting": ["faulting", str(path), "--json"],
        "faulting us": ["faulting", str(path), "--units", "us", "--spacing", "15ft", "--json"],
    }


CASES = list(commands(Path("."), Path("road.csv")))


@pytest.mark.parametrize("case", CASES)
def test_every_subcommand_validates_against_the_one_schema(cli, files, case):
    document = output(cli, *commands(*files)[case])
    jsonschema.validate(document, documents.schema())
    assert document["schema_version"] == documents.SCHEMA_VERSION
    assert document["command"] == commands(*files)[case][0]


def numeric_keys(value, path=""):
    """(path, key) of every number in a document (list items share their parent's path)."""
    if isinstance(value, dict):
        for key, item in value.items():
            if isinstance(item, (int, float)) and not isinstance(item, bool):
                yield path, key
            else:
                yield from numeric_keys(item, f"{path}.{key}")
    elif isinstance(value, list):
        for item in value:
            yield from numeric_keys(item, path)


@pytest.mark.parametrize("case", CASES)
def test_every_number_names_its_unit_or_is_dimensionless(cli, files, case):
    document = output(cli, *commands(*files)[case])
    unnamed = {
        f"{path}.{key}"
        for path, key in numeric_keys(document)
        if not key.endswith(documents.UNIT_SUFFIXES) and key not in documents.DIMENSIONLESS
    }
    assert unnamed == set()


def test_a_document_that_breaks_the_schema_is_refused():
    schema = documents.schema()
    good = documents.envelope("iri", {"speed_kmh": 80.0, "units": "si", "files": []})
    jsonschema.validate(good, schema)
    for broken in (
        {**good, "schema_version": 1},
        {**good, "files": [{"label": "x", "source": "x", "iri": 1.0}]},
        {k: v for k, v in good.items() if k != "warnings"},
        {**good, "command": "nonsense"},
    ):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(broken, schema)


def test_non_finite_numbers_become_null_not_invalid_json():
    text = documents.dumps({"a_m": float("nan"), "b_m": float("inf"), "c": [1.0, float("-inf")]})
    assert json.loads(text) == {"a_m": None, "b_m": None, "c": [1.0, None]}


def test_the_schema_is_shipped_with_the_package():
    from importlib.resources import files as package_files

    shipped = package_files("roadprofile.app").joinpath("schema", "roadprofile.schema.json")
    assert json.loads(shipped.read_text())["$schema"].endswith("2020-12/schema")


def test_an_analysis_with_a_stray_key_is_refused(cli, files):
    schema = documents.schema()
    single = output(cli, "analyze", str(files[1]), "--json")
    jsonschema.validate(single, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**single, "stray_m": 1.0}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**single, "tracks": [single, single]}, schema)


def test_the_cli_guide_states_the_schema_version_the_documents_carry():
    from pathlib import Path

    from roadprofile.app.documents.core import SCHEMA_VERSION

    guide = (Path(__file__).parents[2] / "docs" / "guide" / "cli.rst").read_text()
    assert f'``"{SCHEMA_VERSION}"``: the major part' in guide
