"""The viewer in a real Chromium: it loads offline with no console error, zooms, pans,
lists stretches, draws a bump where the axis says, reads out the IRI `roadprofile iri`
gives, shows hostile strings as text, keeps its state in the URL, and stays fast on 100 km.
"""

from __future__ import annotations

import json

import pytest

from roadprofile.app.cli import main
from tests.view.conftest import BUMP_AT_M, pixel_columns


@pytest.fixture(scope="module")
def bump_view(bump_road, tmp_path_factory):
    path = tmp_path_factory.mktemp("bumpview") / "view.html"
    assert main(["view", str(bump_road), "-o", str(path)]) == 0
    return path


def _range(page):
    return page.evaluate("rpView.range()")


def test_page_loads_offline_with_no_console_error(viewer, bump_view):
    view = viewer()
    page = view.open(bump_view)
    view.check()  # no request but the file, no console error, no dialog
    assert page.locator("#rp-title").text_content().startswith("Road profile")
    panels = page.eval_on_selector_all(".panel", "els => els.map(e => e.dataset.panel)")
    assert panels == ["elevation", "iri", "continuous"]
    lo, hi = _range(page)
    assert lo == pytest.approx(0.0) and hi == pytest.approx(1000.0)


def test_wheel_zoom_narrows_the_range_around_the_cursor(viewer, bump_view):
    page = viewer().open(bump_view)
    box = page.locator(".panel[data-panel=elevation] .u-over").bounding_box()
    x = box["x"] + box["width"] * 0.25
    page.mouse.move(x, box["y"] + box["height"] / 2)
    before = _range(page)
    page.mouse.wheel(0, -400)
    page.wait_for_timeout(100)
    after = _range(page)
    assert after[1] - after[0] < 0.9 * (before[1] - before[0])
    # the distance under the cursor stays under it (a quarter of the way along)
    under = before[0] + 0.25 * (before[1] - before[0])
    assert after[0] < under < after[1]
    assert (under - after[0]) / (after[1] - after[0]) == pytest.approx(0.25, abs=0.02)


def test_drag_box_zooms_and_arrow_keys_pan(viewer, bump_view):
    page = viewer().open(bump_view)
    box = page.locator(".panel[data-panel=elevation] .u-over").bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 0.2 * box["width"], y)
    page.mouse.down()
    page.mouse.move(box["x"] + 0.4 * box["width"], y, steps=5)
    page.mouse.up()
    lo, hi = _range(page)
    assert lo == pytest.approx(200.0, abs=3) and hi == pytest.approx(400.0, abs=3)
    page.keyboard.press("ArrowRight")
    lo2, hi2 = _range(page)
    assert lo2 == pytest.approx(lo + 0.2 * (hi - lo)) and hi2 - lo2 == pytest.approx(hi - lo)


def test_shift_drag_pans_by_the_distance_dragged(viewer, bump_view):
    page = viewer().open(bump_view, "range=200,400")
    box = page.locator(".panel[data-panel=elevation] .u-over").bounding_box()
    y = box["y"] + box["height"] / 2
    page.keyboard.down("Shift")
    page.mouse.move(box["x"] + 0.6 * box["width"], y)
    page.mouse.down()
    page.mouse.move(box["x"] + 0.35 * box["width"], y, steps=5)
    page.mouse.up()
    page.keyboard.up("Shift")
    lo, hi = _range(page)  # a quarter of the width to the left: 50 m further along
    assert lo == pytest.approx(250.0, abs=2) and hi == pytest.approx(450.0, abs=2)


def test_click_on_a_listed_stretch_zooms_to_it(viewer, bump_view):
    page = viewer().open(bump_view)
    rows = page.locator("#rp-stretches tr.stretch.bump")
    found = []
    for i in range(rows.count()):
        start, end = (float(t) for t in rows.nth(i).locator("td").all_text_contents()[2:4])
        if start < BUMP_AT_M < end:
            found.append((i, start, end))
    assert len(found) == 2  # the bump is a must-grind bump of both tracks
    i, start, end = found[0]
    rows.nth(i).click()
    lo, hi = _range(page)
    assert lo < start and end < hi and hi - lo < 20.0


def test_bump_is_drawn_at_the_pixel_column_the_axis_gives(viewer, bump_view):
    # no shading (the stretches panel off, from the URL), only the LEFT track
    page = viewer().open(bump_view, "range=380,445&hide=RIGHT&off=stretches")
    assert _range(page) == pytest.approx([380.0, 445.0])
    over = page.locator(".panel[data-panel=elevation] .u-over")
    box = over.bounding_box()
    png = page.screenshot(clip=box)
    blue = pixel_columns(png, (0x1F, 0x77, 0xB4))
    rows, cols = blue.nonzero()
    top = rows.min()  # the crest: the highest inked pixel of the line
    crest = cols[rows <= top + 1].mean() + box["x"]
    expected = page.evaluate(f"rpView.pixelOf({BUMP_AT_M})")
    assert crest == pytest.approx(expected, abs=2.0)


def test_readout_shows_the_iri_of_roadprofile_iri_json(viewer, bump_road, bump_view, capsys):
    assert main(["iri", str(bump_road), "--segment", "100m", "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    track = next(t for t in document["files"][0]["tracks"] if t["channel"] == "LEFT")
    segment = next(s for s in track["iri_segments"] if s["start_m"] == 400.0)
    page = viewer().open(bump_view)
    box = page.locator(".panel[data-panel=iri] .u-over").bounding_box()
    x = page.evaluate("rpView.pixelOf(450)")
    page.mouse.move(x, box["y"] + box["height"] / 2)
    cell = page.locator("#rp-readout tr[data-series=LEFT] td.iri").text_content()
    assert cell.split()[0] == f"{segment['iri_m_per_km']:.3f}"
    assert "400.0–500.0 m" in cell
    cursor = page.locator("#rp-cursor").text_content()
    assert float(cursor.removesuffix(" m")) == pytest.approx(450.0, abs=1.5)


def test_readout_in_us_units(viewer, bump_road, tmp_path, capsys):
    out = tmp_path / "us.html"
    assert main(["view", str(bump_road), "-o", str(out), "--units", "us"]) == 0
    capsys.readouterr()
    assert main(["iri", str(bump_road), "--segment", "0.1mi", "--json", "--units", "us"]) == 0
    document = json.loads(capsys.readouterr().out)
    track = next(t for t in document["files"][0]["tracks"] if t["channel"] == "LEFT")
    first = track["iri_segments"][0]  # 0-528 ft, in in/mi
    page = viewer().open(out)
    x = page.evaluate("rpView.pixelOf(100)")
    box = page.locator(".panel[data-panel=iri] .u-over").bounding_box()
    page.mouse.move(x, box["y"] + 5)
    cursor = page.locator("#rp-cursor").text_content()
    assert cursor.endswith(" ft")
    assert float(cursor.split()[0]) == pytest.approx(100 / 0.3048, abs=3)
    cell = page.locator("#rp-readout tr[data-series=LEFT] td.iri").text_content()
    assert cell.split()[0] == f"{first['iri_in_per_mi']:.1f}"
    assert "0.0–528.0 ft" in cell


def test_hostile_strings_are_shown_as_text(viewer, tmp_path):
    import roadprofile as rp

    hostile = (
        "<script>alert('x')</script>\"quoted\" 'single'\nnew line <img src=x onerror=alert(1)>"
    )
    road = rp.synthesize("B", length=200.0, dx=0.25, seed=2)
    out = tmp_path / "hostile.html"
    rp.view({hostile: road}, out, title=hostile)
    view = viewer()
    page = view.open(out)
    view.check()
    assert page.locator("#rp-title").text_content() == hostile
    assert page.locator("[data-track]").first.text_content().strip() == hostile.strip()
    assert page.evaluate("document.querySelectorAll('img, main script').length") == 0
    assert "<script>alert('x')</script>" in page.title()  # the tab shows the text too


def test_hostile_path_is_shown_as_text(viewer, bump_road, tmp_path):
    import shutil

    folder = tmp_path / "<img src=x onerror=alert(1)> <script>alert(2)<\\script> \"q\" 'a'\nb"
    folder.mkdir()
    source = folder / "r.erd"
    shutil.copy(bump_road, source)
    out = tmp_path / "path.html"
    assert main(["view", str(source), "-o", str(out)]) == 0
    view = viewer()
    page = view.open(out)
    assert str(source) in page.locator("header .sources").text_content()
    assert page.evaluate("document.querySelectorAll('main script, img').length") == 0


def test_the_url_fragment_keeps_range_and_toggles(viewer, bump_view):
    view = viewer()
    page = view.open(bump_view, "range=100,300&hide=RIGHT&off=continuous")
    assert _range(page) == pytest.approx([100.0, 300.0])
    assert not page.locator("[data-track=RIGHT] input").is_checked()
    assert page.locator(".panel[data-panel=continuous]").is_hidden()
    # a change goes back into the fragment, so the view can be shared
    page.locator("[data-panel-toggle=continuous] input").check()
    page.evaluate("rpView.setRange(500, 600)")
    page.wait_for_timeout(300)
    fragment = page.evaluate("location.hash")
    assert "range=500.000%2C600.000" in fragment and "hide=RIGHT" in fragment
    assert "off=" not in fragment
    again = viewer().open(bump_view, fragment.lstrip("#"))
    assert _range(again) == pytest.approx([500.0, 600.0])


def test_every_sample_is_drawn_at_a_10_m_window(viewer, bump_view):
    page = viewer().open(bump_view, "range=600,610")
    points = page.evaluate("rpView.plots[0].u.data[0].length")
    assert points >= 10 / 0.25  # the samples themselves, not an envelope


def test_100_km_two_tracks_open_in_2_s_and_redraw_in_50_ms(viewer, long_run):
    path, samples = long_run
    assert samples == 800_002
    page = viewer().open(path)
    first = page.evaluate("rpView.firstFrameMs")
    assert first <= 2000.0, f"first frame after {first:.0f} ms"
    # zooms and pans over the whole run, each redraw timed in the page
    times = page.evaluate(
        """() => {
        const out = [];
        const median = (f) => {
          const t = [];
          for (let r = 0; r < 3; r++) {
            const t0 = performance.now();
            f();
            t.push(performance.now() - t0);
          }
          return t.sort((p, q) => p - q)[1];
        };
        const steps = [[0, 100000], [20000, 80000], [45000, 55000], [49000, 51000],
                       [49950, 50050], [49995, 50005], [10000, 10010], [0, 100000],
                       [30000, 90000], [31000, 91000]];
        for (const [a, b] of steps) {
          out.push(median(() => rpView.setRange(a, b)));
        }
        return out;
    }"""
    )
    # each the median of three redraws (a garbage collection is not the drawing's time)
    assert max(times) <= 50.0, f"redraws [ms]: {[round(t, 1) for t in times]}"
    # a real wheel event too
    box = page.locator(".panel[data-panel=elevation] .u-over").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    wheel = []
    for _ in range(3):
        page.mouse.wheel(0, -200)
        page.wait_for_timeout(100)
        wheel.append(page.evaluate("rpView.lastRedrawMs"))
    assert sorted(wheel)[1] <= 50.0, f"wheel redraws [ms]: {wheel}"
