"""The ``roadprofile`` command: analyze, and the subcommands built on the library.

Each subcommand is a small function from parsed arguments to an exit code. Its numbers come
from the library (an analysis from `roadprofile.app.analysis`), its output is a view of them
(`text`, `documents` for ``--json``, `report` for HTML). Bad input becomes one clear line on
stderr, worded with the command's option names, and exit status 2; a closed pipe ends quietly.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import re
import sys
from collections.abc import Sequence

from roadprofile.app.progress import is_terminal
from roadprofile.coherence import MODELS as COHERENCE_MODELS
from roadprofile.profile import ProfileError

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 1
STDIO = "-"

SYNTHETIC_DX_M = 0.05  # spacing of `ride --class` roads: resolves wheel hop at 120 km/h
TRACK_WIDTH_M = 1.5  # --tracks: a car's
COHERENCE = "isotropic"  # --tracks: Dodds and Robson's surface
# `ride --class --tracks`: the synthetic pair is named as `synth --tracks` writes it to ERD
SYNTHETIC_CHANNELS = ("LEFT", "RIGHT")
DETREND_METHODS = ("linear", "poly", "highpass", "moving_average", "none")
FORMATS = ("csv", "erd", "crg")
# the detrending option each method uses: option dest -> (method, library keyword, default)
DETREND_OPTIONS = {
    "order": ("poly", "order", 2),
    "cutoff": ("highpass", "cutoff_wavelength", 50.0),
    "window": ("moving_average", "window", 20.0),
}
# analyze options that only the report uses (the ride and its limits, the report's layout)
REPORT_ONLY = ("speeds", "car", "metric", "warning", "intervention", "title", "iri_segment")
# library parameter -> command-line option, for error messages
OPTION_NAMES = {
    "dx": "--dx",
    "units": "--units",
    "format": "--format",
    "channel": "--channel",
    "gaps": "--gaps",
    "max_gap": "--max-gap",
    "missing": "--missing",
    "implausible": "--accept-implausible",
    "max_shift": "--max-shift",
    "cutoff_wavelength": "--cutoff",
    "order": "--order",
    "window": "--window",
    "speeds_kmh": "--speeds",
    "speed_kmh": "--speed",
    "segment_length": "--segment",
    "iri_segment_length": "--iri-segment",
    "road_class": "--class",
    "gd_n0": "--gd-n0",
    "length": "--length",
    "seed": "--seed",
    "band": "--band",
    "v": "--v",
    "base_length": "--base-length",
    "threshold": "--threshold",
    "blanking_band": "--blanking-band",
    "reference": "--reference",
    "min_runs": "--min-runs",
    "aggregate": "--aggregate",
    "repeatability_threshold": "--repeatability-threshold",
    "accuracy_threshold": "--accuracy-threshold",
    "iri_cv_threshold": "--iri-cv-threshold",
    "min_overlap": "--min-overlap",
    "class_window": "--class-window",
    "workers": "--workers",
    "scheduler": "--scheduler",
    "kurtosis": "--kurtosis",
    "distribution": "--distribution",
    "track_width": "--track-width",
    "coherence": "--coherence",
}
_NAMES = "|".join(sorted(OPTION_NAMES, key=len, reverse=True))
# "pass dx= (e.g. dx=0.25)", "units='mm'", "gaps='interpolate'": a keyword and its value
# a keyword and its value as the library writes them: dx=0.25, gaps='interpolate',
# missing=(value,), threshold='160 in/mi', units= (no value)
_VALUE = r"""(?:'[^']*'|"[^"]*"|\([^)]*\)|[^\s,;)'"]+)?"""
_KEYWORD = re.compile(rf"(\bpass )?(?<![\w.-])({_NAMES})=({_VALUE})")
_LEADING_NAME = re.compile(rf"^({_NAMES}): ")
# a parameter named with an underscore (segment_length) is never a word of prose
_SNAKE = "|".join(sorted((n for n in OPTION_NAMES if "_" in n), key=len, reverse=True))
_SNAKE_NAME = re.compile(rf"(?<![\w.-])({_SNAKE})(?![\w=])")
# options that are flags: the library's keyword value is implied by the flag
_FLAGS = {"--accept-implausible"}


def _option_value(value: str) -> str:
    """A Python literal as typed after an option: 'a' -> a, (v,) -> v, (2.5, 'm') -> '2.5 m'."""
    if value.startswith("(") and value.endswith(")"):
        parts = [part.strip().strip("'\"") for part in value[1:-1].split(",") if part.strip()]
        return parts[0] if len(parts) == 1 else "'" + " ".join(parts) + "'"
    if value[:1] in "'\"" and value[-1:] == value[:1]:
        inner = value[1:-1]
        return f"'{inner}'" if " " in inner else inner
    return value


def _keyword(match: re.Match) -> str:
    said, name, value = match.group(1), match.group(2), match.group(3)
    option = OPTION_NAMES[name]
    end = match.string[match.end() : match.end() + 2]
    if not said and end == " m" and "_" not in name:
        return match.group(0)  # "dx=0.25 m": a value told, not an option to give
    shown = option if option in _FLAGS or not value else f"{option} {_option_value(value)}"
    return f"use {shown}" if said else shown


def option_wording(message: str) -> str:
    """A library message worded for the command line: ``pass dx=`` -> ``use --dx``."""
    message = _LEADING_NAME.sub(lambda m: f"{OPTION_NAMES[m.group(1)]}: ", message)
    message = _KEYWORD.sub(_keyword, message)
    return _SNAKE_NAME.sub(lambda m: OPTION_NAMES[m.group(1)], message)


# -- input -------------------------------------------------------------------------------------
def _read_options(args: argparse.Namespace) -> dict:
    options = {"units": args.units, "dx": args.dx}
    for name in ("channel", "gaps", "max_gap", "missing"):
        if getattr(args, name, None) is not None:
            options[name] = getattr(args, name)
    channel = options.get("channel")
    if isinstance(channel, str) and channel.isdigit():
        options["channel"] = int(channel)  # a 0-based channel index, as the help says
    if options.get("max_gap") is not None and options.get("gaps") != "interpolate":
        raise ProfileError("--max-gap: only used with --gaps interpolate (it bounds the fill)")
    if getattr(args, "accept_implausible", False):
        options["implausible"] = "accept"
    return options


def _read_one(path: str, args: argparse.Namespace):
    """One profile from a file, or from stdin for ``-`` (CSV unless --format says)."""
    import roadprofile as rp

    options = _read_options(args)
    if path == STDIO:
        return rp.read(sys.stdin.buffer, format=args.format or "csv", **options)
    return rp.read(path, format=args.format, **options)


def _read_inputs(paths: Sequence[str], args: argparse.Namespace):
    """(profiles, sources): every PATH in the order given; a directory's files sorted naturally."""
    from pathlib import Path

    import roadprofile as rp
    from roadprofile.app.progress import bar

    if list(paths).count(STDIO) > 1:
        raise ProfileError("-: standard input can be read once; give '-' at most once")
    profiles, sources = [], []
    for path in paths:
        if path != STDIO and Path(path).is_dir():

            def shown(files):
                return bar(files, "reading", describe=lambda f: Path(f).name)

            found = rp.read_passes(
                path, format=args.format, progress=shown, **_read_options(args)
            )
            profiles += found
            sources += [str(p.meta.get("source", p.name)) for p in found]
        else:
            profiles.append(_read_one(path, args))
            sources.append("<stdin>" if path == STDIO else path)
    _check_spacings(profiles, sources)
    return profiles, sources


def _check_spacings(profiles, sources) -> None:
    spacings = [p.dx for p in profiles]
    if max(spacings) - min(spacings) > 1e-9 * max(spacings):
        listing = ", ".join(f"{s}: {p.dx:g} m" for s, p in zip(sources, profiles, strict=True))
        raise ProfileError(
            f"the passes differ in spacing ({listing}); use --dx to resample them onto one"
        )


READ_OPTIONS = ("units", "dx", "format", "channel", "gaps", "max_gap", "missing")


def _refuse_read_options(args: argparse.Namespace, when: str, allowed=()) -> None:
    """Reading options are errors where nothing is read."""
    for dest in READ_OPTIONS:
        if dest not in allowed and getattr(args, dest, None) is not None:
            raise ProfileError(f"--{dest}: only used when a PATH is read, not {when}")


def _note(command: str, text: str, kind: str = "note") -> None:
    print(f"roadprofile {command}: {kind}: {text}", file=sys.stderr)


def _tell(command: str, assumed: Sequence[str], warnings: Sequence[str], *, shown=False) -> None:
    """Assumed units (notes) and implausible results (warnings) on stderr.

    Skipped when the text output, which lists them too (`shown`), goes to a terminal: a
    redirected table or any JSON still has them told on stderr.
    """
    if shown and is_terminal(sys.stdout):
        return
    for text in assumed:
        _note(command, text)
    for text in warnings:
        _note(command, text, "warning")


# -- analyze and report --------------------------------------------------------------------------
def _detrend_options(args: argparse.Namespace) -> dict:
    for dest, (method, keyword, default) in DETREND_OPTIONS.items():
        if args.detrend == method:
            value = getattr(args, dest)
            return {keyword: default if value is None else value}
    return {}


def _refuse_unused(args: argparse.Namespace, *, report: bool) -> None:
    """An option that has no effect in the command given is an error."""
    for dest, (method, _, _) in DETREND_OPTIONS.items():
        if getattr(args, dest) is not None and args.detrend != method:
            raise ProfileError(
                f"--{dest}: only used with --detrend {method} (the method is {args.detrend})"
            )
    if not report:
        for dest in REPORT_ONLY:
            if getattr(args, dest) is not None:
                option = "--" + dest.replace("_", "-")
                raise ProfileError(f"{option}: only used with --report (it shapes the report)")


def _survey(args: argparse.Namespace) -> dict:
    from roadprofile.app.analysis import SURVEY_FIELDS

    return {name: getattr(args, name) for name in SURVEY_FIELDS if getattr(args, name)}


def _track_groups(args: argparse.Namespace):
    """(groups, description): {track: (passes, sources)}; track None for one-track files.

    Files of one elevation channel are passes of one track; files of several (LEFT/RIGHT)
    give a track per channel name, the passes of a track being that channel of each file.
    """
    import roadprofile as rp

    if not args.paths:
        _refuse_read_options(args, "with the bundled passes (no PATH)")
        files = [str(p) for p in rp.datasets.walking_profiler_paths()]
        return {None: (rp.datasets.walking_profiler(), files)}, (
            "bundled walking-profiler passes (synthetic)"
        )
    entries = _read_tracks(args)
    several = [len(tracks) > 1 for _, _, tracks in entries]
    if any(several) and not all(several):
        raise ProfileError(
            "PATH: some files have one elevation channel and some several; give files of one "
            "kind (or --channel to pick one track of each)"
        )
    groups: dict = {}
    for _, source, tracks in entries:
        for channel, profile in tracks.items():
            key = channel if all(several) else None
            passes, sources = groups.setdefault(key, ([], []))
            passes.append(profile)
            sources.append(source)
    _check_spacings(
        [p for ps, _ in groups.values() for p in ps], [s for _, ss in groups.values() for s in ss]
    )
    return groups, ", ".join(args.paths)


def _analysis(args: argparse.Namespace, *, ride: bool):
    """(analyses, source): one analysis per track (of a file's channels), the first the
    left wheel path of a pair, with the pair's MRI and HRI and, for a report, smoothness."""
    import dataclasses

    from roadprofile.app.analysis import analyze, pair_of

    groups, source = _track_groups(args)
    if args.max_shift is not None and all(len(p) < 2 for p, _ in groups.values()):
        raise ProfileError("--max-shift: only used with two or more passes (there is one)")
    options = {}
    if ride:
        options = {
            "car": _car(args.car),
            "speeds_kmh": _speeds(args.speeds or DEFAULT_SPEEDS),
            "thresholds": _thresholds(args),
            "iri_segment_length": args.iri_segment,
            "title": args.title,
        }
    names = [name for name in groups if name is not None]
    pair = _pair(args, dict.fromkeys(names)) if names else None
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
                detrend_options=_detrend_options(args),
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
        _tell(args.command, analysis.notes["input"], analysis.warnings, shown=not args.json)
    return analyses, source


def _write_report(analysis, path: str) -> str:
    from roadprofile.app import report

    if path == STDIO:
        sys.stdout.write(report.render(analysis))
        return STDIO
    return str(report.write(analysis, path))


def cmd_analyze(args: argparse.Namespace) -> int:
    from roadprofile.app import documents, text

    _refuse_us(args)
    _refuse_unused(args, report=bool(args.report))
    if args.report == STDIO:
        raise ProfileError("--report: stdout carries the table; use `roadprofile report -o -`")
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
    return EXIT_OK


def cmd_report(args: argparse.Namespace) -> int:
    from roadprofile.app import documents

    _refuse_us(args)
    _refuse_unused(args, report=True)
    if args.output == STDIO and args.json:
        raise ProfileError("--json: stdout carries the report with -o -; leave --json out")
    analyses, source = _analysis(args, ride=True)
    written = _write_report(analyses[0], args.output)
    if written == STDIO:
        return EXIT_OK
    if args.json:
        document = documents.analysis_document(
            analyses, command="report", source=source, report=written
        )
        print(documents.dumps(document))
    else:
        print(f"roadprofile report: {source}: wrote {written}")
    return EXIT_OK


# -- synth, classify, iri ------------------------------------------------------------------------
# `synth --event SHAPE:at=M,height=M,length=M`: the keywords of rp.add_event, in metres
EVENT_KEYS = ("at", "height", "length")


def _event_spec(text: str) -> tuple[str, dict]:
    """``haversine:at=50,height=0.05,length=0.5`` -> ("haversine", {"at": 50.0, ...})."""
    from roadprofile.synthesis.events import SHAPES

    form = f"expected SHAPE:{'=M,'.join(EVENT_KEYS)}=M (metres)"
    shape, colon, rest = text.partition(":")
    shape = shape.strip()
    if not colon:
        raise ProfileError(f"--event {text!r}: no ':' after the shape; {form}")
    if shape not in SHAPES:
        raise ProfileError(
            f"--event {text!r}: unknown shape {shape!r}; expected one of {', '.join(SHAPES)}"
        )
    values = {}
    for part in rest.split(","):
        key, equals, value = (piece.strip() for piece in part.partition("="))
        if not equals or key not in EVENT_KEYS:
            raise ProfileError(
                f"--event {text!r}: {part.strip()!r} is not at=M, height=M or length=M; {form}"
            )
        if key in values:
            raise ProfileError(f"--event {text!r}: {key!r} is given twice")
        try:
            values[key] = float(value)
        except ValueError:
            raise ProfileError(
                f"--event {text!r}: {part.strip()!r}: expected a number of metres"
            ) from None
    missing = [key for key in EVENT_KEYS if key not in values]
    if missing:
        raise ProfileError(f"--event {text!r}: missing {', '.join(missing)}; {form}")
    return shape, values


def _track_options(args: argparse.Namespace) -> dict | None:
    """`track_width` and `coherence` of ``--tracks`` (``synth``, ``ride --class``), or None
    without it, when ``--track-width`` or ``--coherence`` is an error naming it."""
    if args.tracks:
        return {
            "track_width": TRACK_WIDTH_M if args.track_width is None else args.track_width,
            "coherence": args.coherence or COHERENCE,
        }
    track_options = {"--track-width": args.track_width, "--coherence": args.coherence}
    for option, value in track_options.items():
        if value is not None:
            raise ProfileError(f"{option}: only used with --tracks (two wheel tracks)")
    return None


def cmd_synth(args: argparse.Namespace) -> int:
    import roadprofile as rp
    from roadprofile.app import documents

    if args.output == STDIO and args.json:
        raise ProfileError("--json: stdout carries the profile with -o -; leave --json out")
    # an event's message names the event's own at, height and length, not --length: it is
    # printed as it is, without the library-to-option wording of main()
    try:
        events = [_event_spec(text) for text in args.event or ()]
    except ProfileError as exc:
        print(f"roadprofile synth: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    level = {"gd_n0": args.gd_n0} if args.gd_n0 is not None else {"road_class": args.road_class}
    shape_of = {"distribution": args.distribution, "kurtosis": args.kurtosis}
    tracks = _track_options(args)
    if tracks is not None:
        if args.method != "ifft":
            raise ProfileError("--method: two tracks (--tracks) are made by the inverse FFT only")
        roads = rp.synthesize_tracks(
            **level,
            **shape_of,
            w=args.w,
            length=args.length,
            dx=args.dx,
            seed=args.seed,
            **tracks,
        )
    else:
        roads = (
            rp.synthesize(
                **level,
                **shape_of,
                w=args.w,
                length=args.length,
                dx=args.dx,
                seed=args.seed,
                method=args.method,
            ),
        )
    for text, (shape, values) in zip(args.event or (), events, strict=True):
        try:
            # an event spans the lane: it is added to every track
            roads = tuple(rp.add_event(road, shape, **values) for road in roads)
        except ProfileError as exc:
            print(f"roadprofile synth: error: --event {text!r}: {exc}", file=sys.stderr)
            return EXIT_BAD_INPUT
    road = roads[0]
    written = roads if len(roads) > 1 else road
    crg = {} if args.data_format is None else {"data_format": args.data_format}
    suffix = "" if args.output == STDIO else os.path.splitext(args.output)[1].lower()
    if crg and (args.format or {".crg": "crg"}.get(suffix)) != "crg":
        raise ProfileError("--data-format: only used with OpenCRG output (.crg, --format crg)")
    if args.output == STDIO:
        # KDBI is bytes: they go to the binary stream under stdout
        stdout = sys.stdout.buffer if args.data_format == "KDBI" else sys.stdout
        sys.stdout.flush()
        rp.write(written, stdout, format=args.format or "csv", **crg)
        output = STDIO
    else:
        output = str(rp.write(written, args.output, format=args.format, **crg))
    meta = road.meta
    if args.json:
        document = documents.synth_document(road, output=output, tracks=roads[1:] and roads)
        print(documents.dumps(document))
        return EXIT_OK
    line = (
        f"{output}: {road.n} samples at {road.dx:g} m, class {meta.get('road_class') or '-'}, "
        f"Gd(n0) = {meta.get('gd_n0'):.4g} m^3, w = {meta.get('w'):g}, seed {meta.get('seed')}"
    )
    if meta.get("distribution") == "laplace":
        line += f", Laplace (excess kurtosis {meta.get('kurtosis'):g})"
    if len(roads) > 1:
        line += (
            f", two tracks {meta.get('track_width'):g} m apart ({meta.get('coherence')} "
            "coherence)"
        )
    if events:
        line += ", events: " + "; ".join(
            f"{e['shape']} at {e['at']:g} m" for e in meta.get("events", ())
        )
    # with -o -, stdout is the profile: the summary goes to stderr
    print(line, file=sys.stderr if output == STDIO else sys.stdout)
    return EXIT_OK


def cmd_classify(args: argparse.Namespace) -> int:
    import warnings

    _refuse_us(args)
    import roadprofile as rp
    from roadprofile.app import documents, text
    from roadprofile.app.analysis import assumed_units_note, expected_iri_of, implausible

    rows, assumed, found = [], [], []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for label, source, tracks in _read_tracks(args):
            for channel, profile in tracks.items():
                where = label if len(tracks) == 1 else f"{label} {channel}"
                fit = rp.iso8608.fit(
                    profile, w=None if args.fit_w else 2.0, band=tuple(args.band)
                )
                iri = _iri_or_none(profile)
                rows.append(
                    {
                        "label": where,
                        "source": source,
                        "channel": channel if len(tracks) > 1 else None,
                        "iso8608": documents.fit_object(fit, expected_iri_of(fit)),
                        "iri_m_per_km": iri,
                    }
                )
                assumed.append(assumed_units_note(where, profile))
                found += implausible(where, profile, iri)
    assumed = [n for n in assumed if n]
    notes = assumed + sorted({str(w.message) for w in caught})
    _tell("classify", assumed, found)
    if args.json:
        print(documents.dumps(documents.classify_document(rows, notes=notes, warnings=found)))
        return EXIT_OK
    for row in rows:
        print(text.fit_line(row))
    for note in notes:
        print(f"note: {note}")
    return EXIT_OK


def _iri_or_none(profile) -> float | None:
    """The IRI [m/km] of a profile, None for one shorter than the IRI's 11 m start."""
    import roadprofile as rp

    try:
        return float(rp.iri(profile))
    except rp.ProfileError:
        return None


def _read_tracks(args: argparse.Namespace):
    """[(label, source, {channel: Profile})]: every track of every PATH, in the order given.

    A file with several elevation channels (an ERD with LEFT and RIGHT, a CSV with several
    elevation columns) gives them all, unless --channel picks one.
    """
    import roadprofile as rp
    from roadprofile.app.analysis import pass_labels

    if list(args.paths).count(STDIO) > 1:
        raise ProfileError("-: standard input can be read once; give '-' at most once")
    options = _read_options(args)
    found = []
    for path in args.paths:
        if path != STDIO and os.path.isdir(path):  # a directory: its files, one track each
            passes, sources = _read_inputs([path], args)
            pairs = zip(sources, passes, strict=True)
            found += [(s, {p.meta.get("channel") or "": p}) for s, p in pairs]
            continue
        source = sys.stdin.buffer if path == STDIO else path
        fmt = args.format or ("csv" if path == STDIO else None)
        if args.channel is not None:
            profile = rp.read(source, format=fmt, **options)
            tracks = {str(profile.meta.get("channel") or args.channel): profile}
        else:
            options.pop("channel", None)
            tracks = rp.read_channels(source, format=fmt, **options)
        found.append(("<stdin>" if path == STDIO else path, tracks))
    labels = pass_labels([source for source, _ in found])
    return [(label, source, tracks) for label, (source, tracks) in zip(labels, found, strict=True)]


def _tracks_or_bundled(args: argparse.Namespace):
    """`_read_tracks`, or with no FILE the bundled two-track survey (LEFT, RIGHT)."""
    import roadprofile as rp

    if args.paths:
        return _read_tracks(args)
    _refuse_read_options(args, "with the bundled survey (no FILE)")
    path = str(rp.datasets.two_track_path())
    return [("two_track", path, rp.datasets.two_track())]


def _pair(args: argparse.Namespace, tracks: dict):
    """(left, right) channel names when the tracks are two wheel paths, else None."""
    names = list(tracks)
    if args.left or args.right:
        if not (args.left and args.right):
            raise ProfileError("--left/--right: give both wheel paths, or neither")
        if args.left == args.right:
            raise ProfileError(f"--right: the same channel as --left ({args.left!r})")
        for option, name in (("--left", args.left), ("--right", args.right)):
            if name not in tracks:
                raise ProfileError(f"{option}: no channel {name!r}; the channels are {names}")
        return args.left, args.right
    upper = {name.upper(): name for name in names}
    if len(names) == 2 and {"LEFT", "RIGHT"} <= set(upper):
        return upper["LEFT"], upper["RIGHT"]
    return None


def cmd_iri(args: argparse.Namespace) -> int:
    import roadprofile as rp
    from roadprofile.app import documents, text
    from roadprofile.app.analysis import assumed_units_note, filled_warnings, implausible

    rows, assumed, found = [], [], []
    rated = args.speed == IRI_SPEED_KMH  # the FHWA bands are of the IRI, at 80 km/h
    options = {"speed_kmh": args.speed}
    for label, source, tracks in _read_tracks(args):
        entries = []
        for channel, profile in tracks.items():
            value = float(rp.iri(profile, **options))
            segments = (
                rp.iri(profile, segment_length=args.segment, **options)
                if args.segment is not None
                else None
            )
            entries.append(
                documents.iri_track(channel, profile, value, segments, args.system, rated)
            )
            where = label if len(tracks) == 1 else f"{label} {channel}"
            assumed.append(assumed_units_note(where, profile))
            found += implausible(where, profile, value) + filled_warnings(where, profile)
        pair = _pair(args, tracks)
        pair_entry = None
        if pair is not None:
            left, right = tracks[pair[0]], tracks[pair[1]]
            per = {"segment_length": args.segment} if args.segment is not None else {}
            pair_entry = documents.pair_object(
                pair,
                (left, right),
                (rp.mri(left, right, **options), rp.hri(left, right, **options)),
                (rp.mri(left, right, **per, **options), rp.hri(left, right, **per, **options))
                if per
                else None,
                args.system,
            )
        rows.append({"label": label, "source": source, "tracks": entries, "pair": pair_entry})
    notes = [n for n in assumed if n]
    _tell("iri", notes, found)
    if not rated:
        notes.append(
            f"at {args.speed:g} km/h the quarter car gives a roughness statistic, not the IRI "
            f"(ASTM E1926 runs it at {IRI_SPEED_KMH:g} km/h): no FHWA rating"
        )
    if args.json:
        document = documents.iri_document(
            rows, speed_kmh=args.speed, units=args.system, notes=notes, warnings=found
        )
        print(documents.dumps(document))
        return EXIT_OK
    for row in rows:
        print("\n".join(text.iri_lines(row)))
    return EXIT_OK


# -- smoothness -------------------------------------------------------------------------------
def cmd_smoothness(args: argparse.Namespace) -> int:
    from roadprofile.app import documents, text
    from roadprofile.app.analysis import assumed_units_note, filled_warnings, implausible
    from roadprofile.app.smoothness import smoothness, to_document_body

    files, notes, found = [], [], []
    for label, source, tracks in _tracks_or_bundled(args):
        result = smoothness(
            tracks,
            pair=_pair(args, tracks),
            segment_length=args.segment,
            base_length=args.base_length,
            threshold=args.threshold,
            blanking_band=args.blanking_band,
        )
        for channel, track in result.tracks.items():
            where = label if len(tracks) == 1 else f"{label} {channel}"
            notes.append(assumed_units_note(where, track.profile))
            found += implausible(where, track.profile, track.iri)
            found += filled_warnings(where, track.profile)
        files.append({"label": label, "source": source, **to_document_body(result, args.system)})
    notes = [n for n in notes if n]
    _tell("smoothness", notes, found)
    if args.json:
        body = {"units": args.system, "files": files}
        print(documents.dumps(documents.envelope("smoothness", body, notes=notes, warnings=found)))
        return EXIT_OK
    print(text.smoothness_text(files))
    return EXIT_OK


# -- certify ----------------------------------------------------------------------------------
def cmd_certify(args: argparse.Namespace) -> int:
    import roadprofile as rp
    from roadprofile.app import documents, text
    from roadprofile.app.analysis import assumed_units_note, labelled, pass_labels

    runs, sources = _read_inputs(args.paths, args)
    labels = pass_labels(sources)
    runs = [labelled(p, label) for p, label in zip(runs, labels, strict=True)]
    reference, notes = None, []
    if args.reference is not None:
        reference = _read_one(args.reference, args)
        if abs(reference.dx - runs[0].dx) > 1e-9 * runs[0].dx:  # a reference profiler: finer
            notes.append(
                f"reference {args.reference}: resampled from {reference.dx:g} m onto the runs' "
                f"{runs[0].dx:g} m"
            )
            reference = reference.resample(runs[0].dx)
    options = {
        "repeatability_threshold": args.repeatability_threshold,
        "accuracy_threshold": args.accuracy_threshold,
        "iri_cv_threshold": None if args.no_iri_cv else args.iri_cv_threshold,
        "min_runs": args.min_runs,
        "aggregate": args.aggregate,
        "max_shift": args.max_shift,
        "min_overlap": args.min_overlap,
    }
    result = rp.certify(runs, reference=reference, **options)
    assumed = [assumed_units_note(label, p) for label, p in zip(labels, runs, strict=True)]
    assumed = [n for n in assumed if n]
    notes = assumed + notes
    _tell("certify", assumed, ())
    body = result.to_dict(units=args.system)
    if args.json:
        print(documents.dumps(documents.certify_document(body, notes=notes)))
        return EXIT_OK
    print(text.certify_text(result, body))
    return EXIT_OK


# -- ride --------------------------------------------------------------------------------------
DEFAULT_SPEEDS = "20,40,60,80,100,120"
IRI_SPEED_KMH = 80.0
DEFAULT_METRIC = "aw_mps2"


def _speeds(text: str) -> tuple[float, ...]:
    try:
        speeds = tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise ProfileError(
            f"--speeds: expected comma-separated speeds in km/h, got {text!r}"
        ) from None
    if not speeds:
        raise ProfileError(f"--speeds: expected at least one speed in km/h, got {text!r}")
    return speeds


def _car(path: str | None):
    import json
    from pathlib import Path

    from vehicle.halfcar import HalfCar

    if path is None:
        return HalfCar()
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a UTF-8 text file; expected a JSON or TOML car") from None
    if path.lower().endswith(".toml"):
        if sys.version_info >= (3, 11):
            import tomllib
        else:  # the same parser, as the PyPI backport (a dependency on Python 3.10 only)
            import tomli as tomllib
        try:
            parameters = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ProfileError(f"{path}: not valid TOML: {exc}") from None
    else:
        try:
            parameters = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ProfileError(f"{path}: not valid JSON: line {exc.lineno}: {exc.msg}") from None
    return HalfCar.from_mapping(parameters, source=path)


def _ride_road(args: argparse.Namespace):
    """(road, channels, notes, warnings): the detrended road of the sweep, from one analysis
    per track: a Profile, or for a two-track PATH (left, right) with their channel names."""
    import roadprofile as rp
    from roadprofile.app.analysis import analyze

    if args.road_class:
        if args.path:
            raise ProfileError("--class: give a PATH or --class, not both")
        _refuse_read_options(args, "with --class", allowed=("dx",))
        _refuse_pair_options(args, "with --class (synthetic tracks)")
        return _synthetic_road(args), SYNTHETIC_CHANNELS if args.tracks else None, [], []
    for dest, option in (("length", "--length"), ("seed", "--seed"), ("tracks", "--tracks")):
        if getattr(args, dest):
            raise ProfileError(f"{option}: only used with --class (a synthetic road)")
    for dest, option in (("track_width", "--track-width"), ("coherence", "--coherence")):
        if getattr(args, dest) is not None:
            raise ProfileError(f"{option}: only used with --class and --tracks (synthetic tracks)")
    if not args.path:
        _refuse_read_options(args, "with the bundled passes (no PATH)")
        _refuse_pair_options(args, "with the bundled passes (one track)")
        groups = {None: (rp.datasets.walking_profiler(), rp.datasets.walking_profiler_paths())}
    else:
        if args.channel is not None:
            _refuse_pair_options(args, "with --channel (it picks one track)")
        groups, _ = _track_groups(argparse.Namespace(**{**vars(args), "paths": [args.path]}))
    pair = None
    if None not in groups:
        pair = _pair(args, dict.fromkeys(groups))
        if pair is None:
            raise ProfileError(
                f"PATH: the channels are {list(groups)}; give the wheel paths with --left and "
                "--right, or one track with --channel"
            )
    elif args.left or args.right:
        raise ProfileError("--left/--right: only used with a file of several channels")
    notes, warnings = [], []
    roads = []
    # the same analysis as `analyze`: aligned, averaged, repeatability judged, detrended
    for name in pair or (None,):
        passes, sources = groups[name]
        analysis = analyze(passes, sources=[str(s) for s in sources], ride=False, track=name)
        roads.append(analysis.road)
        notes += [n for n in analysis.notes["input"] if n not in notes]
        warnings += [f"{name}: {w}" if name else w for w in analysis.warnings]
    if pair is None:
        return roads[0], None, notes, warnings
    return tuple(roads), pair, notes, warnings


def _synthetic_road(args: argparse.Namespace):
    """The road of ``ride --class``: one synthetic track, or with ``--tracks`` the (left,
    right) pair of `roadprofile.synthesize_tracks`."""
    import roadprofile as rp

    grid = {
        "length": 1000.0 if args.length is None else args.length,
        "dx": SYNTHETIC_DX_M if args.dx is None else args.dx,
        "seed": 1 if args.seed is None else args.seed,
    }
    tracks = _track_options(args)
    if tracks is None:
        return rp.synthesize(args.road_class, **grid)
    return rp.synthesize_tracks(args.road_class, **grid, **tracks)


def _refuse_pair_options(args: argparse.Namespace, when: str) -> None:
    if args.left or args.right:
        raise ProfileError(f"--left/--right: only used with a two-track PATH, not {when}")


def _thresholds(args: argparse.Namespace):
    from vehicle.sweep import Thresholds

    own_limits = args.warning is not None and args.intervention is not None
    if args.metric not in (None, DEFAULT_METRIC) and not own_limits:
        raise ProfileError(
            f"--metric: {args.metric} needs its own --warning and --intervention (the default "
            f"limits are ISO 2631-1's, of {DEFAULT_METRIC})"
        )
    limits = {"warning": args.warning, "intervention": args.intervention, "metric": args.metric}
    return Thresholds(**{k: v for k, v in limits.items() if v is not None})


def cmd_ride(args: argparse.Namespace) -> int:
    from roadprofile.app import documents, text
    from vehicle.sweep import sweep

    speeds = _speeds(args.speeds or DEFAULT_SPEEDS)
    car = _car(args.car)
    road, channels, assumed, found = _ride_road(args)
    _tell("ride", assumed, found)
    table = sweep(car, road, speeds, thresholds=_thresholds(args))
    if args.json:
        document = documents.ride_document(
            road, car, table, channels=channels, notes=assumed, warnings=found
        )
        print(documents.dumps(document))
        return EXIT_OK
    print(text.sweep_text(table, road, channels=channels))
    return EXIT_OK


# -- survey -----------------------------------------------------------------------------------
EXIT_SOME_FAILED = 3  # survey: the table is written, but some files are error rows


def _survey_read_options(args: argparse.Namespace) -> dict:
    if args.channel is not None:
        raise ProfileError(
            "--channel: survey takes every channel of each file; pick channels with the "
            "'channel' column of a manifest CSV"
        )
    options = _read_options(args)
    if args.format is not None:
        options["format"] = args.format
    return {k: v for k, v in options.items() if v is not None}


def _survey_parts(output: str, resume: bool):
    """The hidden parts directory beside the output; without --resume, a fresh one."""
    import shutil
    from pathlib import Path

    if output == STDIO:
        if resume:
            raise ProfileError("--resume: needs an output file (-o FILE) to keep parts beside")
        return None
    target = Path(output)
    if target.is_dir():
        raise ProfileError(f"-o: {output} is a directory; give a .parquet or .csv file")
    parts = target.parent / f".{target.name}.parts"
    if not resume and parts.exists():
        shutil.rmtree(parts)
    return parts


def _survey_text(document: dict) -> str:
    lines = [
        f"{document['n_files']} files: {document['n_ok']} ok, {document['n_failed']} failed; "
        f"{document['length_km']:.3f} km in {document['n_segments']} segments of "
        f"{document['segment_length_m']:g} m",
        "km per ISO 8608 class (of the first track; windows of "
        f"{document['class_window_m']:g} m): "
        + (", ".join(
            f"{c['road_class'] or '-'} {c['length_km']:.3f}" for c in document["classes"]
        ) or "none"),
    ]
    if document["worst"]:
        lines.append("worst segments by IRI:")
        lines += [
            f"  {w['iri_m_per_km']:7.2f} m/km  {w['source']} {w['track'] or ''} "
            f"{w['start_m']:g}-{w['end_m']:g} m"
            for w in document["worst"]
        ]
    lines += [f"failed: {f['source']}: {f['error']}" for f in document["failed"]]
    if document["output"] != STDIO:
        lines.append(f"Table written to {document['output']}")
    return "\n".join(lines)


def cmd_survey(args: argparse.Namespace) -> int:
    import shutil

    import roadprofile as rp
    from roadprofile.app import documents
    from roadprofile.app.progress import bar
    from roadprofile.survey import connect, write_table

    _refuse_us(args)
    if args.workers is not None and args.workers < 1:
        raise ProfileError(f"--workers: expected at least 1 process, got {args.workers}")
    if args.scheduler and args.workers is not None:
        raise ProfileError("--workers: not used with --scheduler (the cluster's workers work)")
    if args.output == STDIO and args.json:
        raise ProfileError("--json: stdout carries the table with -o -; leave --json out")
    read_options = _survey_read_options(args)
    parts = _survey_parts(args.output, args.resume)
    client = connect(args.scheduler) if args.scheduler else None
    try:
        table = rp.survey(
            args.paths,
            segment_length=args.segment,
            class_window=args.class_window,
            executor=client,
            workers=args.workers,
            read_options=read_options,
            progress=lambda done: bar(done, "surveying"),
            parts=parts,
        )
    finally:
        if client is not None:
            client.close()
    if args.output == STDIO:
        sys.stdout.write(table.to_csv(index=False))
    else:
        write_table(table, args.output)
    if parts is not None:
        shutil.rmtree(parts, ignore_errors=True)
    document = documents.survey_document(
        table,
        output=args.output,
        segment_length=args.segment,
        class_window=args.class_window,
        notes=["km and km per class count each file once, by its first track"],
    )
    if args.json:
        print(documents.dumps(document))
    else:
        print(_survey_text(document), file=sys.stderr if args.output == STDIO else sys.stdout)
    return EXIT_SOME_FAILED if document["n_failed"] else EXIT_OK


# -- the parser ----------------------------------------------------------------------------------
class _HelpFormatter(argparse.HelpFormatter):
    """Every option's help ends with its default (options without one say what happens)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, argparse.SUPPRESS, False):
            return text
        if action.option_strings and action.nargs != 0:
            default = action.default
            if isinstance(default, (tuple, list)):
                default = " ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in default)
            return f"{text} (default: {default})"
        return text


def _subparser(sub, name: str, **kwargs) -> argparse.ArgumentParser:
    return sub.add_parser(name, formatter_class=_HelpFormatter, **kwargs)


def build_parser() -> argparse.ArgumentParser:
    from roadprofile import __version__

    parser = argparse.ArgumentParser(
        prog="roadprofile",
        description="Road profiles: passes, detrending, statistics, ISO 8608, IRI, ride.",
        epilog="PATH or FILE '-' reads standard input (CSV unless --format says otherwise). "
        "Exit status: 0 done, 2 bad input (one line on stderr), 1 an internal error.",
        formatter_class=_HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    analyze = _subparser(
        sub,
        "analyze",
        help="read, align, average, detrend and describe the passes of a section",
        description=(
            "Read the passes (files, directories or '-'; none: the bundled walking-profiler "
            "passes), align and average them, detrend, and print their statistics, ISO 8608 "
            "class, IRI and repeatability."
        ),
    )
    _add_analysis_options(analyze)
    analyze.add_argument("--json", action="store_true", help="print JSON instead of a table")
    analyze.add_argument(
        "--report",
        metavar="FILE.html",
        help="also write a self-contained HTML report (default: none)",
    )
    _add_report_options(analyze)
    analyze.set_defaults(handler=cmd_analyze)

    report = _subparser(
        sub,
        "report",
        help="write the self-contained HTML report of a survey (as analyze --report)",
        description=(
            "Analyse the passes as `analyze` does (none: the bundled walking-profiler "
            "passes) and write one HTML file with the figures and tables: passes and "
            "repeatability, the detrended average and its history, statistics and "
            "histogram, PSD and ISO 8608 class, IRI per interval, the half-car speed sweep."
        ),
    )
    _add_analysis_options(report)
    report.add_argument("-o", "--output", required=True, metavar="FILE.html", help="report file")
    report.add_argument(
        "--json", action="store_true", help="print the analysis as JSON (with the report path)"
    )
    _add_report_options(report)
    report.set_defaults(handler=cmd_report)

    synth = _subparser(
        sub,
        "synth",
        help="synthesise an ISO 8608 road and write it (csv, erd or crg by suffix)",
        description="Synthesise a road whose PSD follows an ISO 8608 class or a given Gd(n0).",
    )
    level = synth.add_mutually_exclusive_group(required=True)
    level.add_argument(
        "--class", dest="road_class", metavar="CLASS", help="ISO 8608 class A-H (geometric mean)"
    )
    level.add_argument("--gd-n0", type=float, help="Gd(n0) at n0 = 0.1 cycles/m [m^3]")
    synth.add_argument("--w", type=float, default=2.0, help="waviness")
    synth.add_argument("--length", type=float, required=True, help="road length [m]")
    synth.add_argument("--dx", type=float, required=True, help="sample spacing [m]")
    synth.add_argument(
        "--seed", type=int, help="random seed (default: drawn, 53 bits, and reported)"
    )
    synth.add_argument("--method", choices=("ifft", "sines"), default="ifft", help="generator")
    synth.add_argument(
        "-o",
        "--output",
        required=True,
        help="file to write (.csv; .tsv .txt .dat tab-separated; .erd; .crg), or - (stdout)",
    )
    synth.add_argument(
        "--format", choices=FORMATS, help="file format (default: from the suffix; - : csv)"
    )
    synth.add_argument(
        "--data-format",
        type=str.upper,
        choices=("LDFI", "KDBI"),
        help="OpenCRG data format, with .crg output: LDFI text (default) or KDBI binary "
        "float64, the elevations bit for bit",
    )
    synth.add_argument(
        "--event",
        action="append",
        metavar="SHAPE:at=M,height=M,length=M",
        help="add an event (repeatable): SHAPE haversine, rectangular, triangular, pothole "
        "(height < 0), step (length: its ramp) or speed_hump (circular arc); at its centre "
        "[m], height (up positive) and length [m], as rp.add_event (default: none)",
    )
    synth.add_argument(
        "--distribution",
        choices=("gaussian", "laplace"),
        default="gaussian",
        help="elevation distribution: gaussian, or laplace (heavy tails, the Laplace "
        "moving average of Bogsjo, Podgorski and Rychlik 2012; needs --kurtosis)",
    )
    synth.add_argument(
        "--kurtosis",
        type=float,
        help="excess kurtosis of the elevations, > 0, with --distribution laplace "
        "(default: none)",
    )
    _add_track_options(
        synth,
        "make two correlated wheel tracks, left and right: the channels LEFT/RIGHT of "
        "one ERD, or two long sections of one OpenCRG at +-track-width/2 (not csv)",
    )
    synth.add_argument("--json", action="store_true", help="print the summary as JSON")
    synth.set_defaults(handler=cmd_synth)

    classify = _subparser(
        sub,
        "classify",
        help="fit the ISO 8608 class of profile files",
        description="Fit Gd(n) = Gd(n0) (n/n0)^-w over an ISO 8608 band; print class and CI.",
    )
    classify.add_argument("paths", nargs="+", metavar="FILE", help="profile files, or -")
    classify.add_argument("--fit-w", action="store_true", help="fit the waviness w too")
    classify.add_argument(
        "--band",
        type=float,
        nargs=2,
        default=(0.011, 2.83),
        metavar=("LOW", "HIGH"),
        help="spatial frequency band [cycles/m]",
    )
    _add_read_options(classify, systems=False)
    classify.add_argument("--json", action="store_true", help="print JSON instead of text")
    classify.set_defaults(handler=cmd_classify)

    iri = _subparser(
        sub,
        "iri",
        help="International Roughness Index (ASTM E1926) of profile files",
        description="IRI [m/km] overall and, with --segment, per fixed interval, each with "
        "its FHWA rating (good / fair / poor).",
    )
    iri.add_argument("paths", nargs="+", metavar="FILE", help="profile files, or -")
    iri.add_argument("--segment", type=float, help="interval length [m] (default: none)")
    iri.add_argument("--speed", type=float, default=80.0, help="simulation speed [km/h]")
    _add_read_options(iri)
    _add_pair_options(iri)
    iri.add_argument("--json", action="store_true", help="print JSON instead of text")
    iri.set_defaults(handler=cmd_iri)

    smooth = _subparser(
        sub,
        "smoothness",
        help="ride statistics of a smoothness specification: IRI, MRI, HRI, RN, PI, "
        "localized roughness",
        description=(
            "Per segment and per track: IRI (ASTM E1926) and Ride Number (ASTM E1489); for two "
            "wheel paths MRI and HRI; the California profilograph index with its must-grind "
            "bumps (ASTM E2955, CT 526); and the stretches where the continuous IRI over "
            "--base-length exceeds --threshold (localized roughness)."
        ),
    )
    smooth.add_argument(
        "paths",
        nargs="*",
        metavar="FILE",
        help="profile files, or - (default: the bundled two-track survey)",
    )
    smooth.add_argument(
        "--segment", type=float, default=160.9344, metavar="M",
        help="reporting segment [m] (0.1 mile)",
    )
    smooth.add_argument(
        "--base-length", type=float, default=7.62, metavar="M",
        help="base length of the continuous IRI [m] (25 ft)",
    )
    smooth.add_argument(
        "--threshold", default="160 in/mi",
        help="localized-roughness threshold of the continuous IRI, with its unit "
        "(e.g. '2.5 m/km', '160 in/mi'; set your specification's)",
    )
    smooth.add_argument(
        "--blanking-band", type=float, metavar="M",
        help="profilograph blanking band [m] (default: 0.00508, 0.2 in)",
    )
    _add_read_options(smooth)
    _add_pair_options(smooth)
    smooth.add_argument("--json", action="store_true", help="print JSON instead of tables")
    smooth.set_defaults(handler=cmd_smoothness)

    certify = _subparser(
        sub,
        "certify",
        help="certify a profiler from repeated runs (AASHTO R 56 style): repeatability, accuracy",
        description=(
            "Synchronise the repeated runs, score every pair by the IRI-filtered "
            "cross-correlation (repeatability) and each run against --reference (accuracy), "
            "check the spread of the runs' IRIs, and give a pass/fail per criterion. The exit "
            "status is 0 whether the profiler passes or not (2 on bad input)."
        ),
    )
    certify.add_argument("paths", nargs="+", metavar="RUN", help="the runs' files (or one -)")
    certify.add_argument(
        "--reference", metavar="FILE", help="reference profile, for accuracy (default: none)"
    )
    certify.add_argument(
        "--repeatability-threshold", type=float, default=0.92,
        help="least cross-correlation of repeated runs (AASHTO R 56, as ProVAL applies it)",
    )
    certify.add_argument(
        "--accuracy-threshold", type=float, default=0.90,
        help="least cross-correlation with the reference (AASHTO R 56)",
    )
    certify.add_argument(
        "--iri-cv-threshold", type=float, default=0.05,
        help="largest coefficient of variation of the runs' IRIs",
    )
    certify.add_argument(
        "--no-iri-cv", action="store_true", help="leave the IRI spread criterion out"
    )
    certify.add_argument("--min-runs", type=int, default=5, help="fewest runs accepted")
    certify.add_argument(
        "--aggregate", choices=("mean", "min"), default="mean",
        help="how the pairs' scores are reduced to one",
    )
    certify.add_argument(
        "--max-shift", type=float, default=2.0, help="largest shift between runs [m]"
    )
    certify.add_argument(
        "--min-overlap",
        type=float,
        default=100.0,
        metavar="M",
        help="least length every pair must share once synchronised [m]",
    )
    _add_read_options(certify, tracks=False)
    certify.add_argument("--json", action="store_true", help="print JSON instead of a table")
    certify.set_defaults(handler=cmd_certify)

    ride = _subparser(
        sub,
        "ride",
        help="half-car speed sweep: body motion, suspension, tyre load, ISO 2631-1 comfort",
        description=(
            "Drive the half-car (the paper's Table 1, or --car FILE) over a road (PATH, a "
            "directory of passes, -, --class, or by default the averaged bundled passes), "
            "detrended, at each speed. A two-track file (LEFT and RIGHT channels, or "
            "--left/--right) is driven on each wheel path, the results side by side."
        ),
    )
    ride.add_argument(
        "path",
        nargs="?",
        metavar="PATH",
        help="a profile file, a directory or - (default: the bundled passes, averaged)",
    )
    _add_ride_options(ride)
    ride.add_argument(
        "--class",
        dest="road_class",
        metavar="CLASS",
        help="synthesise an ISO 8608 road instead (default: none)",
    )
    ride.add_argument(
        "--length", type=float, help="synthetic road length [m] (default: 1000, with --class)"
    )
    ride.add_argument(
        "--dx",
        type=float,
        help=f"spacing [m]: of the synthetic road (default {SYNTHETIC_DX_M:g}), or to resample "
        "a PATH to (default: as read)",
    )
    ride.add_argument("--seed", type=int, help="synthetic road seed (default: 1, with --class)")
    _add_track_options(
        ride,
        "with --class, drive each wheel path of two correlated synthetic tracks, left and "
        "right, as for a two-track file (default: one track)",
    )
    _add_units(ride, systems=False)
    ride.add_argument(
        "--format", choices=FORMATS, help="file format (default: from the content; - : csv)"
    )
    _add_channel_and_gaps(ride, tracks=False)
    _add_pair_options(ride, "of a file of several channels", "; the car drives each wheel path")
    # ride's own default: a file of LEFT and RIGHT is both tracks (not "the only channel")
    ride._option_string_actions["--channel"].help = (
        "one channel of a multi-channel file, by name or 0-based index, the one track "
        "driven (default: a two-track file's LEFT and RIGHT, or --left/--right, each driven)"
    )
    ride.add_argument("--json", action="store_true", help="print JSON instead of a table")
    ride.set_defaults(handler=cmd_ride)

    survey = _subparser(
        sub,
        "survey",
        help="survey a network: IRI, RN, MRI, HRI, filled length and ISO 8608 class per "
        "segment of many files, on all cores or a dask cluster",
        description=(
            "One table of a row per file, track and segment (Parquet for .parquet, else CSV), "
            "written atomically, with a summary (files, km, km per ISO 8608 class, the worst "
            "segments). Each file is read by a worker; a file that fails is an error row and "
            "never stops the survey. Parts are kept in a hidden directory beside the output "
            "until it is written, so an interrupted survey continues with --resume."
        ),
        epilog="Exit status: 0 every file surveyed, 3 the table is written but some files "
        "failed (error rows; listed), 2 bad input (one line on stderr), 1 an internal error.",
    )
    survey.add_argument(
        "paths",
        nargs="+",
        metavar="SOURCE",
        help="profile files, directories (recursively), globs or manifest CSVs (a 'path' "
        "column; optional section, lane, direction, start_m, channel)",
    )
    survey.add_argument(
        "-o", "--output", required=True, metavar="FILE",
        help="the table: .parquet (pyarrow) or .csv, or - (CSV on stdout)",
    )
    survey.add_argument(
        "--workers", type=int, metavar="N",
        help="processes on this machine; 1 runs in-process (default: all cores)",
    )
    survey.add_argument(
        "--scheduler", metavar="ADDRESS",
        help="a dask.distributed scheduler, e.g. tcp://host:8786 (default: none, this machine)",
    )
    survey.add_argument(
        "--segment", type=float, default=100.0, metavar="M", help="reporting segment [m]"
    )
    survey.add_argument(
        "--class-window", type=float, default=1000.0, metavar="M",
        help="window the ISO 8608 class is fitted over [m]; a segment gets its window's",
    )
    survey.add_argument(
        "--resume", action="store_true",
        help="reuse the parts an interrupted survey left beside the output (default: start "
        "afresh)",
    )
    _add_read_options(survey, systems=False)
    survey.add_argument("--json", action="store_true", help="print the summary as JSON")
    survey.set_defaults(handler=cmd_survey)
    return parser


def _add_track_options(parser: argparse.ArgumentParser, tracks_help: str) -> None:
    """``--tracks``, ``--track-width``, ``--coherence`` (read by `_track_options`)."""
    parser.add_argument("--tracks", action="store_true", help=tracks_help)
    parser.add_argument(
        "--track-width",
        type=float,
        help=f"distance between the tracks [m], with --tracks (default: {TRACK_WIDTH_M:g})",
    )
    parser.add_argument(
        "--coherence",
        choices=tuple(COHERENCE_MODELS),
        help="coherence of the tracks, with --tracks: isotropic (Dodds and Robson 1973) or "
        f"ammon (default: {COHERENCE})",
    )


def _add_analysis_options(parser: argparse.ArgumentParser) -> None:
    from roadprofile.app.analysis import SURVEY_FIELDS

    parser.add_argument(
        "paths",
        nargs="*",
        metavar="PATH",
        help="profile files, directories or - (default: the bundled walking-profiler passes)",
    )
    parser.add_argument(
        "--detrend", choices=DETREND_METHODS, default="linear", help="detrending method"
    )
    for dest, (method, _, default) in DETREND_OPTIONS.items():
        what = {
            "order": "polynomial order",
            "cutoff": "high-pass cut-off wavelength [m]",
            "window": "moving-average window [m]",
        }[dest]
        parser.add_argument(
            f"--{dest}",
            type=int if dest == "order" else float,
            help=f"{what}, with --detrend {method} (default: {default:g})",
        )
    parser.add_argument(
        "--max-shift",
        type=float,
        help="largest shift between passes [m], with two or more passes (default: 2)",
    )
    _add_read_options(parser, systems=False)
    _add_pair_options(parser)
    group = parser.add_argument_group("survey fields (default: from the file headers)")
    for name in SURVEY_FIELDS:
        group.add_argument(f"--{name}", help=f"the survey's {name} (default: from the header)")


def _add_ride_options(parser) -> None:
    parser.add_argument("--speeds", help=f"speeds [km/h] (default: {DEFAULT_SPEEDS})")
    parser.add_argument(
        "--car",
        help="car parameters by Table 1 symbol, JSON or TOML (default: the paper's Table 1)",
    )
    parser.add_argument(
        "--metric", help="sweep column the verdict judges (default: aw_mps2, ISO 2631-1)"
    )
    parser.add_argument(
        "--warning",
        type=float,
        metavar="VALUE",
        help="warning threshold of the metric (default: 0.315 m/s2 on aw_mps2, ISO 2631-1; "
        "required with another --metric)",
    )
    parser.add_argument(
        "--intervention",
        type=float,
        metavar="VALUE",
        help="intervention threshold of the metric (default: 0.894 m/s2 on aw_mps2; "
        "required with another --metric)",
    )


def _add_report_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("report")
    group.add_argument("--title", help="heading of the report (default: Road profile report)")
    group.add_argument(
        "--iri-segment",
        type=float,
        metavar="M",
        help="IRI interval [m] (default: the longest of 10, 20, 25, 50, 100, ... 1000 m that "
        "gives at least 8 intervals)",
    )
    _add_ride_options(group)


def _add_read_options(
    parser: argparse.ArgumentParser, *, tracks: bool = True, systems: bool = True
) -> None:
    _add_units(parser, systems=systems)
    parser.add_argument(
        "--dx", type=float, help="resample onto this spacing [m] (default: as read)"
    )
    parser.add_argument(
        "--format", choices=FORMATS, help="file format (default: from the content; - : csv)"
    )
    _add_channel_and_gaps(parser, tracks=tracks)


def _add_units(parser: argparse.ArgumentParser, *, systems: bool = True) -> None:
    what = "elevation unit of files that do not say it (m, mm, in, ...)"
    if systems:
        what += "; or the unit system of the results, si or us (in/mi, ft, in); both may be given"
    parser.add_argument(
        "--units",
        action="append",
        metavar="UNIT",
        help=f"{what} (default: metres, noted; si)",
    )


def _split_units(args: argparse.Namespace) -> None:
    """``--units`` as given (repeatable) -> `args.units` (the file unit), `args.system`."""
    given = list(getattr(args, "units", None) or ())
    systems = [u for u in given if u.strip().lower() in ("si", "us")]
    lengths = [u for u in given if u not in systems]
    if len(systems) > 1 or len(lengths) > 1:
        raise ProfileError(
            f"--units: give at most one file unit and one unit system (si or us), got {given}"
        )
    args.units = lengths[0] if lengths else None
    args.system = systems[0].strip().lower() if systems else "si"


def _refuse_us(args: argparse.Namespace) -> None:
    """The outputs that have no US customary view refuse ``--units us`` (never ignore it)."""
    if getattr(args, "system", "si") == "us":
        raise ProfileError(
            f"--units us: {args.command} reports in SI units; iri and smoothness report in US "
            "customary units"
        )


def _add_pair_options(
    parser: argparse.ArgumentParser, of: str = "of a two-track file, for MRI and HRI",
    then: str = "",
) -> None:
    """``--left`` and ``--right``: the channels of the two wheel paths."""
    for side in ("left", "right"):
        parser.add_argument(
            f"--{side}",
            metavar="CHANNEL",
            help=f"the {side} wheel path {of} (default: the channel named {side.upper()}){then}",
        )


def _add_channel_and_gaps(parser: argparse.ArgumentParser, *, tracks: bool = True) -> None:
    parser.add_argument(
        "--channel",
        help="the channel of a multi-channel file, by name or 0-based index "
        + (
            "(default: every channel, each a track)"
            if tracks
            else "(default: the only one; required for a file of several)"
        ),
    )
    parser.add_argument(
        "--gaps",
        choices=("error", "interpolate"),
        help="missing elevations: an error, or filled linearly up to --max-gap (default: error)",
    )
    parser.add_argument(
        "--max-gap",
        type=float,
        metavar="M",
        help="longest dropout --gaps interpolate fills [m] (default: 0.5)",
    )
    parser.add_argument(
        "--missing",
        type=float,
        action="append",
        metavar="VALUE",
        help="an elevation value that means no data, e.g. -9999, in the file's unit; "
        "repeatable (default: none)",
    )
    parser.add_argument(
        "--accept-implausible",
        action="store_true",
        help="read elevations no road has (jumps of metres, kilometres off) instead of "
        "refusing them",
    )


# -- running -----------------------------------------------------------------------------------
def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    return f"roadprofile: warning: {option_wording(str(message))}\n"


def _silence_stdout() -> None:
    """After a closed pipe: send what is left to /dev/null, so the exit flush stays quiet."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # no real file behind stdout (tests)
        pass


def _os_error(exc: OSError) -> str:
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}{(exc.strerror or str(exc)).lower()}"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``roadprofile`` command; returns the exit code."""
    import warnings

    # a file name that is not UTF-8 (surrogate escapes) prints as its own bytes, as ls does
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, ValueError):
            stream.reconfigure(errors="surrogateescape")
    parser = build_parser()
    args = parser.parse_args(argv)
    shown = warnings.formatwarning
    warnings.formatwarning = _one_line_warning  # a user reads the message, not our source
    command = f"roadprofile {args.command}"
    try:
        _split_units(args)
        code = args.handler(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:  # `roadprofile analyze | head -1`: the reader has what it wanted
        _silence_stdout()
        return EXIT_OK
    except ProfileError as exc:
        print(f"{command}: error: {option_wording(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            _silence_stdout()
            return EXIT_OK
        print(f"{command}: error: {_os_error(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print(f"{command}: error: not enough memory", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug of ours: one line, and the traceback when asked for
        if os.environ.get("ROADPROFILE_TRACEBACK"):
            raise
        print(
            f"{command}: internal error: {type(exc).__name__}: {exc} (a bug: please report "
            "it; ROADPROFILE_TRACEBACK=1 shows where)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    finally:
        warnings.formatwarning = shown


if __name__ == "__main__":
    sys.exit(main())
