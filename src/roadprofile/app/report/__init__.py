"""The HTML report of an `Analysis`: passes, statistics, PSD and ISO 8608 class, IRI, ride.

A view only: `roadprofile.app.analysis.analyze` computes the numbers; `render` formats them
into plain values (text, table rows, PNG figures as data URIs) and fills the Jinja2 templates
of ``roadprofile/app/templates`` with them, into one self-contained page; `write` writes it
atomically.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from roadprofile.app import figure_workers
from roadprofile.app.analysis import AVERAGE, SURVEY_FIELDS
from roadprofile.app.report import ride, sections, smoothness
from roadprofile.app.report.cells import FOLD_ROWS, METRIC_NAMES, Cell, Row, track_text
from roadprofile.app.report.figures import DPI

__all__ = [
    "DPI",
    "FOLD_ROWS",
    "METRIC_NAMES",
    "SECTIONS",
    "TEMPLATE",
    "Cell",
    "Row",
    "context",
    "environment",
    "render",
    "write",
]

#: The sections of the report, in order: anchor -> heading.
SECTIONS = {
    "summary": "Summary",
    "passes": "Passes and their repeatability",
    "profile": "Averaged, detrended profile",
    "statistics": "Statistics of the elevations",
    "psd": "Displacement PSD and ISO 8608 class",
    "iri": "International Roughness Index",
    "smoothness": "Smoothness",
    "paths": "Wheel paths: MRI and HRI",
    "ride": "Ride: half-car speed sweep",
    "methods": "Methods",
}
#: The page template (in ``roadprofile/app/templates``); it includes the others.
TEMPLATE = "report.html.j2"
# notes of the analysis shown in each section (the report's summary shows what was read)
_NOTES = {"summary": ("input",), "methods": (), "paths": ()}


@functools.cache
def environment():
    """The Jinja2 environment of the report's templates (autoescaped, strict).

    The compiled templates are kept in Jinja2's per-user cache directory (keyed by the
    template's source, so an edited template is compiled again): compiling them takes
    about 0.1 s, which a report would otherwise pay each time.
    """
    import jinja2

    return jinja2.Environment(
        loader=jinja2.PackageLoader("roadprofile.app", "templates"),
        autoescape=jinja2.select_autoescape(("html", "j2")),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        bytecode_cache=_bytecode_cache(jinja2),
    )


def _bytecode_cache(jinja2):
    """Jinja2's file cache of compiled templates, or None where it cannot be made; one that
    cannot be read or written is no cache, never an error of the report."""

    class QuietCache(jinja2.FileSystemBytecodeCache):
        def load_bytecode(self, bucket):
            try:
                super().load_bytecode(bucket)
            except (OSError, ValueError, EOFError):
                bucket.reset()

        def dump_bytecode(self, bucket):
            with contextlib.suppress(OSError):
                super().dump_bytecode(bucket)

    try:
        return QuietCache()
    except (OSError, RuntimeError):  # no safe per-user directory
        return None


def _title(analysis) -> str:
    """The page's title: the analysis's, and the wheel path every section is of, if one."""
    path = track_text(analysis.track)
    return analysis.title if path is None else f"{analysis.title}: {path}"


def _header(analysis, view: str | None = None) -> dict:
    import roadprofile

    header = {
        "track": track_text(analysis.track),
        "survey": [(name.capitalize(), analysis.survey.get(name)) for name in SURVEY_FIELDS],
        "sources": list(analysis.sources),
        "created": analysis.created.strftime("%Y-%m-%d %H:%M %Z").strip(),
        "software": f"roadprofile {roadprofile.__version__}",
    }
    if view is not None:  # only with a view: the reports without are as they were
        from urllib.parse import quote

        # percent-encoded: a file name is a relative address, never a scheme (javascript:)
        header["view"] = {"href": quote(view), "text": view}
    return header


def _notes(analysis) -> dict[str, list[str]]:
    """The notes each section shows: those of its sections of the analysis (`_NOTES`)."""
    return {
        key: [
            text for section in _NOTES.get(key, (key,)) for text in analysis.notes.get(section, ())
        ]
        for key in SECTIONS
    }


def context(analysis, *, view: str | None = None) -> dict[str, Any]:
    """The values the templates show: text, table rows (`Row`, `Cell`) and figure URIs.

    Every figure is drawn here; the templates only place and escape what they are given.
    `view`: the address of the interactive view of the same profiles (``roadprofile
    view``), linked from the header.
    """
    import roadprofile

    with figure_workers.drawing():  # the figures: drawn in parallel where workers are
        values = _context(analysis, roadprofile.__version__, view)
        # the page's templates: loaded while the workers draw (Jinja2 keeps them)
        environment().get_template(TEMPLATE)
    return values


def _context(analysis, version: str, view: str | None) -> dict[str, Any]:
    # the sections of the costliest figures first (the PSD's log axes, the ride's panels):
    # where figure workers draw them, they start on those while the rest is asked for
    costliest = {
        "psd": sections.psd_section(analysis),
        "ride": ride.ride_section(analysis),
    }
    return {
        "title": _title(analysis),
        "version": version,
        "sections": SECTIONS,
        "average": AVERAGE,
        "header": _header(analysis, view),
        "notes": _notes(analysis),
        "summary": sections.summary_section(analysis),
        "passes": sections.passes_section(analysis),
        "profile": sections.profile_section(analysis),
        "statistics": sections.statistics_section(analysis),
        "iri": sections.iri_section(analysis),
        "smoothness": smoothness.smoothness_section(analysis),
        "paths": smoothness.paths_section(analysis),
        "methods": ride.methods_section(analysis),
        **costliest,
    }


def _chunks(analysis, view: str | None = None) -> Iterator[str]:
    values = context(analysis, view=view)
    return environment().get_template(TEMPLATE).generate(values)


# -- the page ------------------------------------------------------------------------------
def render(analysis) -> str:
    """The report of `analysis` as one self-contained HTML page (no external resource).

    Parameters
    ----------
    analysis : roadprofile.app.analysis.Analysis
        From `roadprofile.app.analysis.analyze`.

    Returns
    -------
    str
        The HTML text: figures are PNG images in ``data:`` URIs, the styles in one
        ``<style>`` element, links only to anchors of the page itself.
    """
    return "".join(_chunks(analysis))


def write(analysis, path: str | Path, *, view: str | None = None) -> Path:
    """Write the report of `analysis` to `path`, atomically.

    The page goes to a temporary file beside `path` that replaces it only once complete:
    on any error `path` is left as it was (absent or with its old content).

    Parameters
    ----------
    analysis : roadprofile.app.analysis.Analysis
        From `roadprofile.app.analysis.analyze`.
    path : str or Path
        The file to write (usually ``*.html``).
    view : str, optional
        The address (relative to `path`) of the interactive view of the same profiles,
        linked from the header.

    Returns
    -------
    Path
        `path`.

    Raises
    ------
    ProfileError
        If the directory of `path` does not exist or `path` is a directory.
    """
    from roadprofile.io.atomic import write_page

    return write_page(path, _chunks(analysis, view), what="report")
