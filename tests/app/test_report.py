"""The HTML report: a view of an Analysis, from templates, self-contained, the numbers shown."""

import base64
import inspect
import io
import re
import shutil
from html.parser import HTMLParser
from importlib import resources

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.app import report
from roadprofile.app.analysis import analyze, iri_interval

# the library warns when a short profile cannot reach the whole ISO 8608 band: expected here
pytestmark = [
    pytest.mark.filterwarnings("ignore:ISO 8608 fit:UserWarning"),
    pytest.mark.filterwarnings("ignore:synthesize:UserWarning"),
]

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DATA_PNG = "data:image/png;base64,"


class Page(HTMLParser):
    """The parts of the page the tests look at: tags, headings, table cells, list items."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []
        self.headings: list[str] = []
        self.section_ids: list[str] = []
        self.cells: dict[tuple[str, str], dict[str, tuple[str | None, str]]] = {}
        self.items: list[str] = []
        self._section = self._row = None
        self._h2 = self._cell = self._li = None
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append((tag, attrs))
        if tag == "section":
            self._section = attrs.get("id")
            self.section_ids.append(self._section)
        elif tag == "h2":
            self._h2 = []
        elif tag == "tr":
            self._row = attrs.get("data-row")
        elif tag == "td" and "data-field" in attrs:
            self._cell = (attrs["data-field"], attrs.get("data-value"), [])
        elif tag == "li":
            self._li = []

    def handle_data(self, data):
        for buffer in (self._h2, self._cell[2] if self._cell else None, self._li):
            if buffer is not None:
                buffer.append(data)

    def handle_endtag(self, tag):
        if tag == "h2" and self._h2 is not None:
            self.headings.append("".join(self._h2).strip())
            self._h2 = None
        elif tag == "td" and self._cell is not None:
            field, value, text = self._cell
            row = self.cells.setdefault((self._section, self._row), {})
            row[field] = (value, "".join(text).strip())
            self._cell = None
        elif tag == "li" and self._li is not None:
            self.items.append("".join(self._li).strip())
            self._li = None

    def row(self, section: str, key: str) -> dict[str, tuple[str | None, str]]:
        return self.cells[(section, key)]


def decimals(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


def assert_shown(cell, value: float, scale: float = 1.0) -> None:
    """The cell carries `value` exactly and shows it rounded to the digits it prints."""
    data_value, text = cell
    assert float(data_value) == value
    half_unit = 0.5 * 10.0 ** -decimals(text)
    assert float(text) == pytest.approx(value * scale, abs=half_unit * (1 + 1e-9))


def embedded_pngs(page: Page) -> list[bytes]:
    images = []
    for tag, attrs in page.tags:
        if tag == "img":
            src = attrs.get("src", "")
            assert src.startswith(DATA_PNG), src[:60]
            images.append(base64.b64decode(src[len(DATA_PNG) :], validate=True))
    return images


def without_images(text: str) -> str:
    """The page without its base64 figures (which may hold any run of letters)."""
    return re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", text)


def part(text: str, start: str, end: str) -> str:
    """The readable text (tags removed, entities kept) of `text` from `start` to `end`."""
    piece = text[text.index(start) : text.index(end, text.index(start))]
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", piece))


def section(text: str, key: str) -> str:
    return part(text, f'<section id="{key}">', "</section>")


SURVEY = {"operator": "J. Smith", "date": "2024-05-02"}


@pytest.fixture(scope="module")
def bundled():
    passes = rp.datasets.walking_profiler()
    sources = [str(p) for p in rp.datasets.walking_profiler_paths()]
    analysis = analyze(passes, sources=sources, survey=SURVEY)
    text = report.render(analysis)
    return passes, analysis, text, Page(text)


@pytest.fixture(scope="module")
def road():
    """The detrended average, made here independently of the report."""
    return rp.detrend(rp.average(rp.datasets.walking_profiler()), "linear")


# -- self-contained ---------------------------------------------------------------------
def test_every_image_is_an_embedded_png_that_decodes(bundled):
    import matplotlib.image as mpimg

    *_, page = bundled
    images = embedded_pngs(page)
    assert len(images) == 6  # passes, profile, histogram, PSD, IRI, ride
    for data in images:
        assert data[:8] == PNG_SIGNATURE
        pixels = mpimg.imread(io.BytesIO(data), format="png")
        assert pixels.ndim == 3 and pixels.shape[0] > 200 and pixels.shape[1] > 400
        assert np.ptp(pixels[..., :3]) > 0.5  # something is drawn, not a blank canvas


def test_no_external_resource_is_referenced(bundled):
    *_, text, page = bundled
    for tag, attrs in page.tags:
        assert tag not in ("link", "script", "iframe", "object", "embed", "base"), tag
        if "src" in attrs:
            assert attrs["src"].startswith("data:"), (tag, attrs["src"][:60])
        if "href" in attrs:
            assert attrs["href"].startswith("#"), (tag, attrs["href"])
    ids = {attrs["id"] for _, attrs in page.tags if "id" in attrs}
    anchors = {attrs["href"][1:] for _, attrs in page.tags if "href" in attrs}
    assert anchors <= ids  # every link lands on the page itself
    # base64 may hold "//"; the rest of the page holds no address and no style import
    rest = without_images(text)
    for fragment in ("http:", "https:", "//", "url(", "@import", "<script", "<link", 'src="http'):
        assert fragment not in rest, fragment


def test_the_styles_are_inline_and_the_page_declares_its_encoding(bundled):
    *_, text, page = bundled
    assert [tag for tag, _ in page.tags].count("style") == 1
    assert any(tag == "meta" and attrs.get("charset") == "utf-8" for tag, attrs in page.tags)
    assert text.startswith("<!DOCTYPE html>")
    css = resources.files("roadprofile.app").joinpath("templates", "report.css").read_text()
    style = text[text.index("<style>") + len("<style>") : text.index("</style>")]
    assert style.strip() == css.strip()  # the template's stylesheet, inline and unescaped


def test_each_section_heading_is_present_in_order(bundled):
    *_, page = bundled
    assert page.headings == list(report.SECTIONS.values())
    assert page.section_ids == list(report.SECTIONS)


def test_header_names_the_source_files_and_the_version(bundled):
    *_, page = bundled
    for path in rp.datasets.walking_profiler_paths():
        assert str(path) in page.items
    assert f"roadprofile {rp.__version__}" in bundled[2]


def test_the_versions_line_names_the_installed_libraries(bundled):
    # matplotlib's is the drawing process's (`figures.matplotlib_version`): the installed one
    from importlib.metadata import version

    import numpy
    import pandas
    import scipy

    expected = (
        f"NumPy {numpy.__version__}, SciPy {scipy.__version__}, pandas {pandas.__version__}, "
        f"matplotlib {version('matplotlib')}."
    )
    assert expected in bundled[2]


# -- the page is made from templates ------------------------------------------------------
def test_the_markup_lives_in_the_templates_not_in_python():
    templates = resources.files("roadprofile.app").joinpath("templates")
    names = {entry.name for entry in templates.iterdir()}
    assert {report.TEMPLATE, "layout.html.j2", "macros.html.j2", "report.css"} <= names
    source = inspect.getsource(report)
    elements = "html|head|body|section|table|tr|td|th|div|p|ul|li|img|figure|caption"
    tags = re.findall(rf"</?(?:{elements})\b", source)
    assert tags == []
    assert "import html" not in source  # escaping is the templates' (autoescape)


def copy_templates(directory):
    shutil.copytree(str(resources.files("roadprofile.app").joinpath("templates")), directory)
    return directory


def environment_over(directory):
    import jinja2

    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(directory),
        autoescape=jinja2.select_autoescape(("html", "j2")),
        undefined=jinja2.StrictUndefined,
    )


def test_render_fills_the_packaged_templates_through_the_jinja_environment(tmp_path, monkeypatch):
    env = report.environment()
    assert env.undefined.__name__ == "StrictUndefined"
    assert env.autoescape(report.TEMPLATE) and not env.autoescape("report.css")
    # the same templates elsewhere, with one change: render shows the change, so the page
    # comes from them and from nothing else
    directory = copy_templates(tmp_path / "templates")
    css = directory / "report.css"
    css.write_text(css.read_text() + "\n.marker-from-the-template { color: red; }\n")
    section_heading = directory / "layout.html.j2"
    section_heading.write_text(
        section_heading.read_text().replace("<h2>{{ heading }}</h2>", "<h2>§ {{ heading }}</h2>")
    )
    monkeypatch.setattr(report, "environment", lambda: environment_over(directory))
    profile = rp.synthesize("A", length=60.0, dx=0.1, seed=2).derive(step="test", name="one")
    page = Page(text := report.render(analyze(profile, ride=False)))
    assert ".marker-from-the-template" in text
    assert page.headings == [f"§ {heading}" for heading in report.SECTIONS.values()]


def test_a_template_failing_midway_leaves_no_partial_file(tmp_path, monkeypatch):
    directory = copy_templates(tmp_path / "templates")
    child = directory / report.TEMPLATE
    # the methods come last: by then the head and the other sections were written out
    block = "{% block methods %}"
    child.write_text(child.read_text().replace(block, block + "{{ no_such_value }}"))
    monkeypatch.setattr(report, "environment", lambda: environment_over(directory))
    analysis = analyze(rp.synthesize("A", length=60.0, dx=0.1, seed=2), ride=False)
    out = tmp_path / "out"
    out.mkdir()
    target = out / "report.html"
    with pytest.raises(Exception, match="no_such_value"):
        report.write(analysis, target)
    assert list(out.iterdir()) == []
    target.write_text("old report", encoding="utf-8")
    with pytest.raises(Exception, match="no_such_value"):
        report.write(analysis, target)
    assert target.read_text(encoding="utf-8") == "old report"
    assert list(out.iterdir()) == [target]


def test_text_from_the_data_is_escaped():
    truth = rp.synthesize("A", length=60.0, dx=0.1, seed=2)
    profile = rp.Profile(truth.elevation, truth.dx, name="<script>")
    survey = {"operator": 'O\'Brien & "Sons" <b>', "section": "<img src=x onerror=alert(1)>"}
    text = report.render(analyze(profile, ride=False, survey=survey))
    page = Page(text)
    assert "<script" not in text.lower() and "<img src=x" not in text and "<b>" not in text
    assert "&lt;script&gt;" in text
    assert "O&#39;Brien &amp; &#34;Sons&#34; &lt;b&gt;" in text
    assert page.row("statistics", "<script>")["profile"] == ("<script>", "<script>")


# -- the survey header --------------------------------------------------------------------
def test_the_header_shows_every_survey_field_given_or_not(bundled):
    _, analysis, text, _ = bundled
    header = part(text, "<header>", "</header>")
    assert "Operator J. Smith" in header and "Date 2024-05-02" in header
    for field in ("Section", "Lane", "Direction", "Device"):
        assert f"{field} not given" in header
    assert "Report made " + analysis.created.strftime("%Y-%m-%d %H:%M") in header
    assert "Source files" in header


def test_survey_fields_come_from_the_file_headers_too(tmp_path):
    truth = rp.synthesize("B", length=60.0, dx=0.1, seed=8)
    header = {"Section ID": "12B", "Lane": "2", "Direction": "northbound", "Profiler": "WP-7"}
    profile = rp.Profile(truth.elevation, 0.1, name="run", meta={"header": header})
    text = report.render(analyze(profile, ride=False, survey={"operator": "A. N. Other"}))
    shown = part(text, "<header>", "</header>")
    for expected in ("Section 12B", "Lane 2", "Direction northbound", "Device WP-7"):
        assert expected in shown
    assert "Operator A. N. Other" in shown and "Date not given" in shown


# -- IRI and its condition ----------------------------------------------------------------
GOOD_BELOW_M_PER_KM = 95 * 0.0254 / 1.609344  # FHWA: good below 95 in/mi
POOR_ABOVE_M_PER_KM = 170 * 0.0254 / 1.609344  # poor above 170 in/mi


def fhwa(iri_m_per_km: float) -> str:
    if iri_m_per_km < GOOD_BELOW_M_PER_KM:
        return "good"
    return "fair" if iri_m_per_km <= POOR_ABOVE_M_PER_KM else "poor"


@pytest.mark.parametrize(("scale", "rating"), [(0.5, "good"), (1.0, "fair"), (2.0, "poor")])
def test_the_fhwa_condition_is_shown_beside_a_known_iri(scale, rating):
    from roadprofile.app.conditions import IRI_BANDS_SOURCE

    # a class A road (IRI 2.18 m/km), scaled: the IRI is linear in the elevations
    truth = rp.synthesize("A", length=200.0, dx=0.05, seed=11)
    road = rp.Profile(truth.elevation * scale, truth.dx, name=f"A x {scale:g}")
    iri = float(rp.iri(rp.detrend(road, "linear")))
    assert fhwa(iri) == rating and abs(iri - 2.18 * scale) < 0.01 * scale
    text = report.render(analyze(road, ride=False))
    shown = section(text, "iri")
    in_per_mi = iri / (0.0254 / 1.609344)
    assert f"Overall IRI: {iri:.2f} m/km ({in_per_mi:.0f} in/mi)" in shown
    assert f"{rating} on the FHWA scale" in shown
    assert IRI_BANDS_SOURCE in shown
    # the bands in both units
    assert "good below 1.50 below 95" in shown
    assert "fair 1.50–2.68 95–170" in shown and "poor above 2.68 above 170" in shown
    summary = section(text, "summary")
    assert f"{iri:.2f} m/km ({in_per_mi:.0f} in/mi) overall: {rating} (FHWA)" in summary


def test_every_iri_interval_has_its_fhwa_condition(bundled, road):
    *_, page = bundled
    segments = rp.iri(road, segment_length=10.0)
    ratings = set()
    for interval, value in segments.items():
        row = page.row("iri", f"{interval.left:g}")
        assert row["condition"][1] == fhwa(value)
        assert_shown(row["iri_in_per_mi"], value / (0.0254 / 1.609344))
        ratings.add(fhwa(value))
    assert len(ratings) > 1  # the bundled intervals span more than one band


# -- the numbers ------------------------------------------------------------------------
STATS_SHOWN = {  # field -> scale of the shown value (mm for lengths)
    "mean": 1e3,
    "std": 1e3,
    "rms": 1e3,
    "ra": 1e3,
    "peak_to_valley": 1e3,
    "skewness": 1.0,
    "kurtosis": 1.0,
}


def test_statistics_table_equals_describe_of_each_detrended_pass_and_the_average(bundled, road):
    passes, *_, page = bundled
    expected = {p.name: rp.describe(rp.detrend(p, "linear")) for p in passes}
    expected["average"] = rp.describe(road)
    for name, stats in expected.items():
        row = page.row("statistics", name)
        for field, scale in STATS_SHOWN.items():
            assert_shown(row[field], getattr(stats, field), scale)
        assert row["n"][1] == str(stats.n)
        assert row["n_groups"][1] == str(stats.n_groups)
        # Sturges as the paper writes it: n = 1 + 3.32 log10 N, rounded up
        assert stats.n_groups == int(np.ceil(1 + 3.32 * np.log10(stats.n)))


def test_class_and_interval_shown_equal_the_iso8608_fit(bundled, road):
    *_, page = bundled
    fit = rp.iso8608.fit(road)
    assert page.row("psd", "class")["road_class"][1] == fit.road_class
    assert_shown(page.row("psd", "Gd(n0)")["gd_n0"], fit.gd_n0, 1e6)
    interval = page.row("psd", "interval")
    assert_shown(interval["gd_n0_ci_low"], fit.gd_n0_ci[0], 1e6)
    assert_shown(interval["gd_n0_ci_high"], fit.gd_n0_ci[1], 1e6)
    limits = rp.iso8608.classes().loc[fit.road_class]
    lower, upper = (float(v[0]) for v in page.row("psd", "class limits").values())
    assert lower <= fit.gd_n0 < upper
    assert (lower, upper) == (limits["gd_n0_lower_m3"], limits["gd_n0_upper_m3"])


def test_iri_shown_equals_the_astm_iri_overall_and_per_interval(bundled, road):
    _, analysis, _, page = bundled
    assert analysis.iri == rp.iri(road)
    length = iri_interval(road.length)
    assert length == 10.0  # a 150 m section: at least 8 intervals of a round length
    segments = rp.iri(road, segment_length=length)
    for interval, value in segments.items():
        row = page.row("iri", f"{interval.left:g}")
        assert_shown(row["iri"], value)
        assert_shown(row["from"], interval.left)
    # the interval IRIs are the overall one shared out by length, within a slope sample each
    by_length = np.average(segments, weights=segments.index.length)
    assert by_length == pytest.approx(analysis.iri, rel=road.dx / length)
    assert_shown(page.row("iri", "average")["iri"], analysis.iri)


def test_repeatability_table_equals_rp_repeatability(bundled):
    passes, *_, page = bundled
    table = rp.repeatability(passes)
    for _, pair in table.iterrows():
        row = page.row("passes", f"{pair['name_i']} / {pair['name_j']}")
        assert_shown(row["correlation"], pair["correlation"])
        assert_shown(row["shift_m"], pair["shift_m"])
        assert_shown(row["rms_difference_m"], pair["rms_difference_m"], 1e3)


def test_sweep_table_equals_vehicle_sweep_of_the_half_car_over_the_road(bundled, road):
    import vehicle

    *_, page = bundled
    expected = vehicle.sweep(vehicle.HalfCar(), road)
    for speed, want in expected.iterrows():
        row = page.row("ride", f"{speed:g}")
        assert_shown(row["body_disp_rms_m"], want["body_disp_rms_m"], 1e3)
        assert_shown(row["body_vel_peak_mps"], want["body_vel_peak_mps"], 1e3)
        assert_shown(row["body_acc_peak_mps2"], want["body_acc_peak_mps2"])
        assert_shown(row["aw_mps2"], want["aw_mps2"])
        assert row["verdict"][1] == want["verdict"]
        assert row["comfort"][1] == want["comfort"]


def test_history_lists_every_processing_step_of_the_profile(bundled, road):
    *_, page = bundled
    for step in road.history:
        assert step in page.items
    assert any(step.startswith("detrend linear") for step in road.history)


def test_methods_name_the_car_and_the_thresholds_with_their_source(bundled):
    import vehicle

    _, analysis, text, page = bundled
    car = vehicle.HalfCar()
    for symbol, value in car.to_dict().items():
        assert float(page.row("methods", symbol)["value"][0]) == value
    assert analysis.thresholds.source in text.replace("&#39;", "'")
    assert "ASTM E1926-08" in text and "ISO 8608" in text and "ISO 2631-1" in text


# -- the ride, worded as comfort and threshold flags ---------------------------------------
def test_the_word_safe_appears_nowhere(bundled):
    *_, text, _ = bundled
    assert "safe" not in without_images(text).lower()


def test_the_summary_words_comfort_and_verdict_per_speed(road):
    import vehicle

    car = vehicle.HalfCar()
    aw = vehicle.sweep(car, road, (20, 60, 100))["aw_mps2"]
    # limits at the 60 and 100 km/h values: one speed of each verdict
    limits = vehicle.Thresholds(warning=aw[60], intervention=aw[100])
    passes = rp.datasets.walking_profiler()
    analysis = analyze(passes, speeds_kmh=(20, 60, 100), thresholds=limits, survey=SURVEY)
    summary = section(report.render(analysis), "summary")
    assert (
        "Ride verdict below the warning limit at 20 km/h; warning at 60 km/h; "
        "intervention at 100 km/h" in summary
    )
    comfort = analysis.sweep["comfort"]
    runs = []
    for speed, label in comfort.items():
        if runs and runs[-1][0] == label:
            runs[-1][1].append(speed)
        else:
            runs.append((label, [speed]))
    words = "; ".join(
        f"{label} at "
        + (f"{s[0]:g}–{s[-1]:g}" if len(s) > 2 else ", ".join(f"{v:g}" for v in s))
        + " km/h"
        for label, s in runs
    )
    assert f"Ride comfort (ISO 2631-1) {words}" in summary


# -- warnings and notes -------------------------------------------------------------------
def test_warnings_are_shown_in_a_box_at_the_top_of_the_summary():
    truth = rp.synthesize("B", length=80.0, dx=0.1, seed=6)
    # elevations in mm read as metres: an IRI no road has
    in_mm = rp.Profile(truth.elevation * 1e3, 0.1, name="in_mm")
    analysis = analyze(in_mm, ride=False)
    assert analysis.warnings
    text = report.render(analysis)
    summary = text[text.index('<section id="summary">') :]
    box = summary[summary.index('<div class="warnings"') : summary.index("</div>")]
    assert summary.index('<div class="warnings"') < summary.index('<table class="summary">')
    for warning in analysis.warnings:
        assert warning.replace("'", "&#39;") in box


def test_passes_that_are_not_repeatable_say_so():
    one = rp.synthesize("B", length=80.0, dx=0.1, seed=1)
    other = rp.synthesize("B", length=80.0, dx=0.1, seed=2)
    passes = [one.derive(step="x", name="a"), other.derive(step="x", name="b")]
    analysis = analyze(passes, sources=["a", "b"], ride=False)
    assert analysis.repeatable is False
    text = report.render(analysis)
    assert "The passes are not repeatable" in section(text, "passes")
    assert "repeatability: a / b" in section(text, "summary")  # the analysis's warning


def test_input_notes_are_shown_in_the_summary():
    truth = rp.synthesize("A", length=60.0, dx=0.1, seed=2)
    profile = rp.Profile(truth.elevation, 0.1, name="bare", meta={"units_assumed": ["elevation"]})
    analysis = analyze(profile, ride=False)
    (note,) = analysis.notes["input"]
    assert note in section(report.render(analysis), "summary")


# -- other surveys and failures -----------------------------------------------------------
def test_a_failing_figure_leaves_no_partial_file(bundled, tmp_path, monkeypatch):
    _, analysis, *_ = bundled

    def broken(_analysis):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(report.figures, "ride_figure", broken)
    target = tmp_path / "report.html"
    with pytest.raises(RuntimeError, match="figure failed"):
        report.write(analysis, target)
    assert list(tmp_path.iterdir()) == []


def test_write_writes_the_rendered_page(tmp_path):
    analysis = analyze(rp.synthesize("A", length=60.0, dx=0.1, seed=2), ride=False)
    target = report.write(analysis, tmp_path / "report.html")
    assert target == tmp_path / "report.html"
    assert target.read_text(encoding="utf-8") == report.render(analysis)


def test_writing_into_a_missing_directory_is_one_clear_error(bundled, tmp_path):
    _, analysis, *_ = bundled
    missing = tmp_path / "nope" / "report.html"
    with pytest.raises(rp.ProfileError, match="does not exist"):
        report.write(analysis, missing)
    assert not missing.parent.exists()


def test_one_pass_gives_a_report_without_repeatability():
    profile = rp.synthesize("A", length=60.0, dx=0.1, seed=2).derive(step="test", name="one")
    analysis = analyze(profile, speeds_kmh=(60,))
    page = Page(report.render(analysis))
    assert analysis.repeatability is None and analysis.aligned == ()
    assert page.headings == list(report.SECTIONS.values())
    assert not [key for key in page.cells if key[0] == "passes"]
    assert {key[1] for key in page.cells if key[0] == "ride"} == {"60"}


def test_no_ride_asked_gives_no_ride_table_and_no_car():
    profile = rp.synthesize("A", length=60.0, dx=0.1, seed=2)
    text = report.render(analyze(profile, ride=False))
    page = Page(text)
    assert "No ride was asked for" in section(text, "ride")
    assert not [key for key in page.cells if key[0] in ("ride", "methods")]
    assert page.headings == list(report.SECTIONS.values())


def test_a_profile_too_short_for_iri_is_reported_with_a_note():
    profile = rp.synthesize("C", length=8.0, dx=0.05, seed=3)
    analysis = analyze(profile, speeds_kmh=(20,))
    text = report.render(analysis)
    assert analysis.iri is None
    assert any("IRI: not computed" in note for note in analysis.notes["iri"])
    assert "11 m" in section(text, "iri")
    assert all(data[:8] == PNG_SIGNATURE for data in embedded_pngs(Page(text)))


# -- smoothness and the two wheel paths (issue 9) -------------------------------------------
@pytest.fixture(scope="module")
def two_paths():
    import dataclasses

    from roadprofile.app.analysis import pair_of

    tracks = rp.datasets.two_track()
    left = analyze(tracks["LEFT"], ride=False, smoothness=True, track="LEFT")
    right = analyze(tracks["RIGHT"], ride=False, track="RIGHT")
    analysis = dataclasses.replace(left, pair=pair_of(left, right))
    text = report.render(analysis)
    return tracks, analysis, right, text, Page(text)


def band_highpass(profile):
    """The survey's 1000 m track as the analysis detrends it by default: the ISO 8608
    band's high-pass, at its longest wavelength 1/0.011 cycles/m (the standard's number)."""
    return rp.detrend(profile, "highpass", cutoff_wavelength=1 / 0.011)


def test_smoothness_shows_the_library_iri_ride_number_and_profile_index(two_paths):
    tracks, analysis, _, text, page = two_paths
    road = band_highpass(tracks["LEFT"])  # independently of the report
    overall = page.row("smoothness", "iri")
    assert_shown(overall["iri"], float(rp.iri(road)))
    assert overall["iri_condition"][1] == fhwa(float(rp.iri(road)))
    assert_shown(page.row("smoothness", "ride_number")["ride_number"], float(rp.ride_number(road)))
    pi = rp.profile_index(road, segment_length=100.0)
    assert_shown(page.row("smoothness", "pi")["pi"], pi.pi)
    us = rp.profile_index(road, segment_length=100.0, units="us").pi
    value, shown = page.row("smoothness", "pi")["pi_in_per_mi"]
    assert float(value) == pytest.approx(us, rel=1e-12) and shown == f"{us:.2f}"
    segments = rp.ride_number(road, segment_length=100.0)
    for interval, value in segments.items():
        assert_shown(page.row("smoothness", f"{interval.left:g}")["ride_number"], value)
    for interval, value in pi.segments["pi_mm_per_km"].items():
        assert float(page.row("smoothness", f"{interval.left:g}")["pi"][0]) == value
    assert "Smoothness" in page.headings


def test_smoothness_lists_every_localized_stretch_and_must_grind_bump(two_paths):
    tracks, analysis, _, text, page = two_paths
    road = band_highpass(tracks["LEFT"])
    stretches = rp.localized_roughness(road, base_length=7.62, threshold="160 in/mi")
    assert len(stretches) > 0
    shown = sorted(k[1] for k in page.cells if k[0] == "smoothness" and k[1].startswith("stretch"))
    assert len(shown) == len(stretches)
    for i, row in enumerate(stretches.itertuples(index=False)):
        cells = page.row("smoothness", f"stretch {i + 1}")
        assert_shown(cells["start"], row.start_m)
        assert_shown(cells["length"], row.length_m)
        assert_shown(cells["peak_iri"], row.peak_iri_m_per_km)
    bumps = rp.profile_index(road).bumps
    shown = [k for k in page.cells if k[0] == "smoothness" and k[1].startswith("bump ")]
    assert len(shown) == len(bumps) == 1  # the bundled survey's one bump, at 300 m
    assert 299.0 <= bumps["at_m"].iloc[0] <= 301.0
    body = section(text, "smoothness")
    assert "160 in/mi" in body and "7.62 m (25 ft)" in body


def test_a_long_list_of_must_grind_bumps_folds():
    rough = rp.synthesize("C", length=600, dx=0.25, seed=4)  # bumps everywhere
    analysis = analyze(rough, ride=False, smoothness=True)
    bumps = analysis.smoothness.tracks[analysis.road_label].profile_index.bumps
    assert len(bumps) > report.FOLD_ROWS
    body = section(report.render(analysis), "smoothness")
    assert f"{len(bumps)} rows (click to show)" in body


def test_smoothness_figure_is_an_embedded_png(two_paths):
    *_, text, page = two_paths
    start = text.index('<section id="smoothness">')
    piece = text[start : text.index("</section>", start)]
    uris = re.findall(r'<img src="([^"]+)"', piece)
    assert len(uris) == 1 and uris[0].startswith(DATA_PNG)
    data = base64.b64decode(uris[0][len(DATA_PNG) :], validate=True)
    assert data[:8] == PNG_SIGNATURE


def test_smoothness_methods_cite_the_standards_and_what_is_unverified(two_paths):
    *_, text, _ = two_paths
    methods = section(text, "methods")
    for cited in ("E1926", "E1489", "E2955", "California Test 526", "25 ft", "FHWA"):
        assert cited in methods, cited
    unverified = methods[methods.index("Not verified") :]
    for constant in ("5120", "390", "160", "1 m", "0.03 in", "2 ft"):
        assert constant in unverified, constant


def test_wheel_paths_show_each_iri_and_mri_hri_of_the_library(two_paths):
    tracks, analysis, right, text, page = two_paths
    left_road = band_highpass(tracks["LEFT"])
    right_road = band_highpass(tracks["RIGHT"])
    assert_shown(page.row("paths", "LEFT")["iri"], float(rp.iri(left_road)))
    assert_shown(page.row("paths", "RIGHT")["iri"], right.iri)
    mri, hri = float(rp.mri(left_road, right_road)), float(rp.hri(left_road, right_road))
    for key, value in (("mri", mri), ("hri", hri)):
        cells = page.row("paths", key)
        assert_shown(cells["iri"], value)
        value_us, shown = cells["iri_in_per_mi"]
        assert float(value_us) == pytest.approx(value * 1.609344 / 0.0254, rel=1e-12)
        assert shown == f"{value * 1.609344 / 0.0254:.0f}"
        assert cells["iri_condition"][1] == fhwa(value)
    per = rp.hri(left_road, right_road, segment_length=analysis.iri_segment_length)
    for interval, value in per.items():
        assert_shown(page.row("paths", f"{interval.left:g}")["hri"], value)


def test_the_title_and_header_name_the_wheel_path_of_the_sections(two_paths):
    *_, text, page = two_paths
    header = part(text, "<header>", "</header>")
    assert "Left wheel path (LEFT)" in header
    title = text[text.index("<title>") : text.index("</title>")]
    assert "Left wheel path (LEFT)" in title
    assert "Right wheel path (RIGHT)" in section(text, "paths")


def test_the_page_with_smoothness_stays_self_contained(two_paths):
    *_, text, page = two_paths
    assert page.headings == list(report.SECTIONS.values())
    for tag, attrs in page.tags:
        assert tag not in ("link", "script", "iframe", "object", "embed", "base"), tag
        if "src" in attrs:
            assert attrs["src"].startswith("data:")
        if "href" in attrs:
            assert attrs["href"].startswith("#")
    rest = without_images(text)
    for fragment in ("http:", "https:", "//", "url(", "@import"):
        assert fragment not in rest, fragment
    # passes, profile, histogram, PSD, IRI and the continuous IRI (no ride)
    assert len(embedded_pngs(page)) == 6


def test_without_smoothness_or_pair_the_sections_say_not_asked(bundled):
    _, analysis, text, page = bundled
    assert analysis.smoothness is None and analysis.pair is None
    assert "No smoothness was asked for" in section(text, "smoothness")
    assert "One wheel path" in section(text, "paths")
    assert not [key for key in page.cells if key[0] in ("smoothness", "paths")]
    assert "Wheel path" not in part(text, "<header>", "</header>")
    assert "wheel path" not in text[text.index("<title>") : text.index("</title>")].lower()


def test_a_smoothness_that_failed_says_so_in_its_own_section():
    profile = rp.synthesize("C", length=8.0, dx=0.05, seed=3)
    analysis = analyze(profile, ride=False, smoothness=True)
    text = report.render(analysis)
    assert analysis.smoothness is None
    body = section(text, "smoothness")
    assert "could not be computed" in body and "smoothness: not computed" in body
    assert "smoothness: not computed" not in section(text, "iri")
