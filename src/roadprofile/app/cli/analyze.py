"""``roadprofile analyze`` and ``roadprofile report``: the analysis of a section's passes.

The analysis is `roadprofile.app.analysis.analyze`'s, one per track; this module turns the
options into its arguments and prints a view of it (text, JSON, or the HTML report).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from roadprofile.app.cli import exclusions, inputs
from roadprofile.app.cli.options import DEFAULT_SPEEDS, DETREND_OPTIONS, REPORT_ONLY, STDIO
from roadprofile.app.cli.output import tell
from roadprofile.app.cli.status import ExitStatus
from roadprofile.app.cli.wording import UsageError
from roadprofile.profile import ProfileError
from roadprofile.smoothness import one_run_per_road

__all__ = ["run_analyze", "run_report", "thresholds"]


def detrend_options(args: argparse.Namespace) -> dict:
    """The keyword of the detrending method chosen, with its default unless given."""
    for dest, (method, keyword, default) in DETREND_OPTIONS.items():
        if args.detrend == method:
            value = getattr(args, dest)
            return {keyword: default if value is None else value}
    return {}


def _refuse_unused(args: argparse.Namespace, *, report: bool) -> None:
    """An option that has no effect in the command given is an error."""
    for dest, (method, _, _) in DETREND_OPTIONS.items():
        if getattr(args, dest) is not None and args.detrend != method:
            used = args.detrend or "the default's, given no --detrend"
            raise UsageError(f"--{dest}: only used with --detrend {method} (the method is {used})")
    if not report:
        for dest in REPORT_ONLY:
            if getattr(args, dest) is not None:
                option = "--" + dest.replace("_", "-")
                raise UsageError(f"{option}: only used with --report (it shapes the report)")


def _survey(args: argparse.Namespace) -> dict:
    from roadprofile.app.analysis import SURVEY_FIELDS

    return {name: getattr(args, name) for name in SURVEY_FIELDS if getattr(args, name)}


def thresholds(args: argparse.Namespace):
    """The verdict's limits of ``--metric``, ``--warning`` and ``--intervention``."""
    from roadprofile.app.cli.options import DEFAULT_METRIC
    from vehicle.sweep import Thresholds

    own_limits = args.warning is not None and args.intervention is not None
    if args.metric not in (None, DEFAULT_METRIC) and not own_limits:
        raise UsageError(
            f"--metric: {args.metric} needs its own --warning and --intervention (the default "
            f"limits are ISO 2631-1's, of {DEFAULT_METRIC})"
        )
    limits = {"warning": args.warning, "intervention": args.intervention, "metric": args.metric}
    try:
        return Thresholds(**{k: v for k, v in limits.items() if v is not None})
    except ProfileError as exc:  # the library names its keywords: say them as options
        message = str(exc).removeprefix("thresholds: ")
        for name in ("intervention", "warning"):
            message = message.replace(name, f"--{name}")
        raise UsageError(f"--warning/--intervention: {message}") from None


def _excluded(args: argparse.Namespace, groups: dict, source: str) -> tuple[dict, str]:
    """The passes of each track with the stretches of ``--exclude`` and ``--exclusions``
    (`roadprofile.app.cli.exclusions.apply`, as for iri and smoothness), and the source."""
    out = {}
    for name, (passes, sources) in groups.items():
        files = [(src, src, {name: p}) for p, src in zip(passes, sources, strict=True)]
        out[name] = ([tracks[name] for _, _, tracks in exclusions.apply(args, files)], sources)
    return out, source


@one_run_per_road  # the tracks' analyses and their pair's MRI/HRI share the runs
def _analysis(args: argparse.Namespace, *, ride: bool):
    """(analyses, source): one analysis per track (of a file's channels), the first the
    left wheel path of a pair, with the pair's MRI and HRI and, for a report, smoothness."""
    from roadprofile.app.analysis import analyze, pair_of

    groups, source = _excluded(args, *inputs.track_groups(args))
    if args.max_shift is not None and all(len(p) < 2 for p, _ in groups.values()):
        raise UsageError("--max-shift: only used with two or more passes (there is one)")
    options = {}
    if ride:
        options = {
            "car": inputs.car(args.car),
            "speeds_kmh": inputs.speeds(DEFAULT_SPEEDS if args.speeds is None else args.speeds),
            "thresholds": thresholds(args),
            "iri_segment_length": args.iri_segment,
            "title": args.title,
        }
    names = [name for name in groups if name is not None]
    pair = inputs.pair(args, dict.fromkeys(names)) if names else None
    if pair is not None:  # the left wheel path first: the report is of it
        names = [pair[0], pair[1], *[n for n in names if n not in pair]]
    analyses = []
    for name in names or [None]:
        passes, sources = groups[name]
        analyses.append(
            analyze(
                passes,
                sources=sources,
                detrend=args.detrend,
                detrend_options=detrend_options(args),
                max_shift=2.0 if args.max_shift is None else args.max_shift,
                ride=ride,
                survey=_survey(args),
                track=name,
                smoothness=ride,  # the report shows the road's smoothness
                **options,
            )
        )
    if pair is not None:
        analyses[0] = dataclasses.replace(analyses[0], pair=pair_of(analyses[0], analyses[1]))
    for analysis in analyses:
        tell(args.command, analysis.notes["input"], analysis.warnings, shown=not args.json)
    return analyses, source


def _write_report(analysis, path: str, view: str | None = None) -> str:
    from roadprofile.app import report

    if path == STDIO:
        sys.stdout.write(report.render(analysis))
        return STDIO
    return str(report.write(analysis, path, view=view))


def _write_view(analysis, source: str, path: str, report: str) -> str:
    """The viewer of the report's profiles (each pass detrended, and their average), with
    its IRI per interval; its address relative to the report's folder."""
    import os

    from roadprofile.app.view import view_files

    written = view_files(
        [(analysis.title, source, dict(analysis.detrended))],
        path,
        title=analysis.title,
        segment_length=analysis.iri_segment_length,
    )
    folder = os.path.dirname(os.path.abspath(report)) if report != STDIO else os.getcwd()
    return os.path.relpath(os.path.abspath(written), folder)


def run_analyze(args: argparse.Namespace) -> ExitStatus:
    """``analyze``: the table (or JSON) of the analysis; with --report, the report too."""
    from roadprofile.app import documents, text

    inputs.refuse_us(args)
    _refuse_unused(args, report=bool(args.report))
    if args.report == STDIO:
        raise UsageError("--report: stdout carries the table; use `roadprofile report -o -`")
    if args.report:
        from roadprofile.app import figure_workers
        from roadprofile.io.atomic import check_folder


        check_folder(args.report)  # told before the work, as survey tells its -o
        figure_workers.wanted()  # a bad ROADPROFILE_FIGURE_WORKERS told before the work
    analyses, source = _analysis(args, ride=bool(args.report))
    # the report first: if it cannot be written, the one line of error is all the output
    written = _write_report(analyses[0], args.report) if args.report else None
    if args.json:
        document = documents.analysis_document(
            analyses, command="analyze", source=source, report=written
        )
        print(documents.dumps(document))
    else:
        print("\n\n".join(text.analysis_text(a, source) for a in analyses))
        if analyses[0].pair is not None:
            print()
            print(text.pair_text(analyses[0].pair))
        if written:
            print()
            print(f"Report written to {written}")
    return ExitStatus.OK


def run_report(args: argparse.Namespace) -> ExitStatus:
    """``report``: the HTML report of the analysis (``-o -``: on stdout)."""
    from roadprofile.app import documents, figure_workers

    inputs.refuse_us(args)
    _refuse_unused(args, report=True)
    if args.output == STDIO and args.json:
        raise UsageError("--json: stdout carries the report with -o -; leave --json out")
    if args.output != STDIO:
        from roadprofile.io.atomic import check_folder

        check_folder(args.output)
    if args.view is not None:
        if args.output == STDIO:
            raise UsageError("--view: the report on stdout cannot link to it; give -o FILE")
        from roadprofile.io.atomic import check_folder

        check_folder(args.view)
    figure_workers.wanted()  # a bad ROADPROFILE_FIGURE_WORKERS told before the work
    analyses, source = _analysis(args, ride=True)
    view = None
    if args.view is not None:
        view = _write_view(analyses[0], source, args.view, args.output)
    written = _write_report(analyses[0], args.output, view)
    if written == STDIO:
        return ExitStatus.OK
    if args.json:
        document = documents.analysis_document(
            analyses, command="report", source=source, report=written
        )
        print(documents.dumps(document))
    else:
        print(f"roadprofile report: {source}: wrote {written}")
        if view is not None:
            print(f"roadprofile report: {source}: wrote {args.view} (linked from the report)")
    return ExitStatus.OK
