"""The HTML report of ``roadprofile certify``: the verdict, the runs, the cross-correlations.

A view only: `roadprofile.certify` computes every number (per track of the runs); `render`
formats them into table rows (`roadprofile.app.report.cells`) and figures
(`roadprofile.app.report.certification_figures`) and fills the template
``certification.html.j2`` (on the analysis report's layout) into one self-contained page;
`write` writes it atomically.
"""

from __future__ import annotations

import datetime
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from roadprofile.app.report import certification_figures as figures
from roadprofile.app.report import environment
from roadprofile.app.report.cells import Row, data_table, fixed, number_cell, text_cell, track_text

__all__ = ["SECTIONS", "TEMPLATE", "TITLE", "context", "render", "write"]

#: The sections of the report, in order: anchor -> heading.
SECTIONS = {
    "verdict": "Verdict",
    "runs": "The runs, IRI-filtered and synchronised",
    "correlations": "Cross-correlation against shift",
    "iri": "IRI per run and per segment",
    "methods": "Methods",
}
#: The page template (in ``roadprofile/app/templates``).
TEMPLATE = "certification.html.j2"
#: The heading of the page.
TITLE = "Profiler certification"
# criterion -> what it is, as the verdict table names it
_CRITERIA = {
    "repeatability": "IRI-filtered cross-correlation of the runs' pairs",
    "accuracy": "IRI-filtered cross-correlation of the runs with the reference",
    "iri_cv": "IRI spread: coefficient of variation of the runs' IRIs",
}
_PASSED = {True: "pass", False: "FAIL"}


def _criteria_table(result) -> dict:
    rows = []
    for row in result.criteria.itertuples():
        cells = [
            text_cell("criterion", row.criterion),
            text_cell("what", _CRITERIA.get(row.criterion, row.criterion)),
            number_cell("value", row.value, fixed(row.value, 4)),
            text_cell("comparison", row.comparison),
            number_cell("threshold", row.threshold, f"{row.threshold:g}"),
            text_cell(
                "passed",
                _PASSED[bool(row.passed)],
                css="verdict " + ("below-warning" if row.passed else "intervention"),
            ),
        ]
        rows.append(Row(row.criterion, cells))
    headers = ["criterion", "what is judged", "value", "", "threshold", "verdict"]
    return data_table(headers, rows, css="data verdict")


def _pairs_table(table, first: str, second: str) -> dict:
    """A row per pair (or run against the reference): shift, overlap, score, IRIs."""
    columns = {
        "shift_m": ("synchronisation shift [m]", 3),
        "iri_shift_m": ("shift of the peak [m]", 3),
        "overlap_m": ("overlap [m]", 1),
        "iri_correlation": ("IRI-filtered cross-correlation [–]", 4),
    }
    rows = []
    for _, row in table.iterrows():
        key = f"{row[first]} / {row[second]}" if second else str(row[first])
        cells = [text_cell("pair", key)]
        cells += [number_cell(c, row[c], fixed(row[c], d)) for c, (_, d) in columns.items()]
        rows.append(Row(key, cells))
    headers = ["pair" if second else "run", *(h for h, _ in columns.values())]
    return data_table(headers, rows)


def _iri_table(result) -> dict:
    rows = [
        Row(
            str(row.name),
            [
                text_cell("run", row.name),
                number_cell("iri_m_per_km", row.iri_m_per_km, fixed(row.iri_m_per_km, 3)),
            ],
        )
        for row in result.iri.itertuples()
    ]
    return data_table(["run", "IRI over the common stretch [m/km]"], rows, css="data narrow")


def _threshold(result, criterion: str) -> float:
    return float(result.criteria.set_index("criterion").loc[criterion, "threshold"])


def _curves(result, criterion: str) -> list[dict]:
    """A figure per pair (`repeatability`) or per run against the reference (`accuracy`)."""
    if criterion == "accuracy":
        table, curves = result.accuracy, result.accuracy_correlations
        names = [f"{name} against the reference" for name in table["name"]]
    else:
        table, curves = result.repeatability, result.correlations
        names = [f"{a} / {b}" for a, b in zip(table["name_i"], table["name_j"], strict=True)]
    threshold = _threshold(result, criterion)
    return [
        {"pair": name, "figure": figures.correlation_figure(curve, threshold, name)}
        for name, curve in zip(names, curves, strict=True)
    ]


def _track(track, result) -> dict:
    """Everything the page shows of one track's certification."""
    accuracy = result.accuracy is not None
    return {
        "name": track_text(track),
        "key": "runs" if track is None else str(track),
        "passed": bool(result.passed),
        "verdict": "PASSED" if result.passed else "FAILED",
        "n_runs": len(result.iri),
        "aggregate": result.aggregate,
        "overlap": f"{result.overlap_m:.1f}",
        "criteria": _criteria_table(result),
        "sources": [(row.criterion, row.source) for row in result.criteria.itertuples()],
        "overlay": figures.overlay_figure(result),
        "detail": f"{figures.DETAIL_M:g}",
        "reference_shown": result.filtered_reference is not None,
        "pairs": _pairs_table(result.repeatability, "name_i", "name_j"),
        "pair_curves": _curves(result, "repeatability"),
        "accuracy": _pairs_table(result.accuracy, "name", "") if accuracy else None,
        "accuracy_curves": _curves(result, "accuracy") if accuracy else [],
        "iri_figure": figures.iri_figure(result),
        "iri_table": _iri_table(result),
        "segment_length": None if result.segment_length is None else f"{result.segment_length:g}",
    }


def context(
    results: Mapping[Any, Any], *, sources: Sequence[str] = (), notes: Sequence[str] = ()
) -> dict[str, Any]:
    """The values the template shows, for `results` (track -> `Certification`, the one
    track None for runs of one channel): text, table rows and figure URIs."""
    import roadprofile

    tracks = [_track(track, result) for track, result in results.items()]
    return {
        "title": TITLE,
        "version": roadprofile.__version__,
        "sections": SECTIONS,
        "header": {
            "track": None,
            "survey": [],
            "sources": list(sources),
            "created": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
            "software": f"roadprofile {roadprofile.__version__}",
        },
        "notes": {key: list(notes) if key == "verdict" else [] for key in SECTIONS},
        "passed": all(t["passed"] for t in tracks),
        "tracks": tracks,
        "several": len(tracks) > 1,
    }


def _chunks(results, **kwargs) -> Iterator[str]:
    return environment().get_template(TEMPLATE).generate(context(results, **kwargs))


def render(
    results: Mapping[Any, Any], *, sources: Sequence[str] = (), notes: Sequence[str] = ()
) -> str:
    """The report of `results` as one self-contained HTML page (no external resource).

    Parameters
    ----------
    results : mapping
        Track (a channel name, or None for runs of one channel) -> the
        `roadprofile.smoothness.certification.Certification` of its runs.
    sources : sequence of str
        The files read, for the page's header.
    notes : sequence of str
        What was assumed or done to the input (the notes of ``certify --json``).

    Returns
    -------
    str
        The HTML text: figures as PNG ``data:`` URIs, styles inline, links to anchors only.
    """
    return "".join(_chunks(results, sources=sources, notes=notes))


def write(
    results: Mapping[Any, Any],
    path: str | Path,
    *,
    sources: Sequence[str] = (),
    notes: Sequence[str] = (),
) -> Path:
    """Write the report of `results` (as `render`) to `path`, atomically.

    Returns
    -------
    Path
        `path`.

    Raises
    ------
    ProfileError
        If the folder of `path` does not exist or `path` is a directory; on any error
        `path` is left as it was.
    """
    from roadprofile.io.atomic import write_page

    return write_page(path, _chunks(results, sources=sources, notes=notes), what="report")
