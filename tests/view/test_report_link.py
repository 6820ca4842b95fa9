"""``roadprofile report --view``: the report links to the viewer of its profiles, and the
two agree on the IRI per interval."""

from __future__ import annotations

import json
import re

from roadprofile.app.analysis import AVERAGE
from roadprofile.app.cli import main


def page_data(path) -> dict:
    """The data of a viewer page (its application/json script element)."""
    html = path.read_text(encoding="utf-8")
    found = re.search(r'<script type="application/json" id="rp-data">(.*?)</script>', html, re.S)
    return json.loads(found.group(1))


def test_report_links_to_a_view_of_the_same_iri_per_interval(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "views").mkdir()
    code = main(["report", "-o", "r.html", "--view", "views/v.html", "--speeds", "60", "--json"])
    assert code == 0
    document = json.loads(capsys.readouterr().out)
    report = (tmp_path / "r.html").read_text(encoding="utf-8")
    assert '<a href="views/v.html">views/v.html</a>' in report
    data = page_data(tmp_path / "views" / "v.html")
    names = [s["name"] for s in data["series"]]
    assert AVERAGE in names and len(names) == 4  # three passes and their average
    segments = next(s for s in data["segments"] if s["track"] == AVERAGE)
    expected = document["road"]["iri_segments"]
    assert [round(v, 9) for v in segments["start"]] == [round(r["start_m"], 9) for r in expected]
    for value, row in zip(segments["iri"], expected, strict=True):
        assert abs(value - row["iri_m_per_km"]) < 1e-12


def test_report_view_needs_a_report_file(capsys):
    assert main(["report", "-o", "-", "--view", "v.html"]) == 2
    assert "--view" in capsys.readouterr().err
