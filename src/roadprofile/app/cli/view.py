"""``roadprofile view``: one self-contained interactive HTML viewer of profile files, or the
network overview of a survey table (`roadprofile.view`)."""

from __future__ import annotations

import argparse

from roadprofile.app.cli import exclusions, inputs
from roadprofile.app.cli.lengths import DISTANCE, segment_default
from roadprofile.app.cli.option_groups import (
    add_exclusion_options,
    add_pair_options,
    add_read_options,
    subparser,
)
from roadprofile.app.cli.output import tell
from roadprofile.app.cli.status import ExitStatus
from roadprofile.app.cli.wording import UsageError

__all__ = ["DEFAULT_OUTPUT", "add_parser", "run"]

#: The file written without -o.
DEFAULT_OUTPUT = "view.html"
# the profiles' options: not given, the library's defaults (`roadprofile.view`)
_PROFILE_OPTIONS = {"segment_length": "--segment", "base_length": "--base-length",
                    "threshold": "--threshold"}


def add_parser(sub) -> argparse.ArgumentParser:
    """The ``view`` subcommand's parser, its handler `run`."""
    view = subparser(
        sub,
        "view",
        help="write an interactive HTML viewer of profiles (or of a survey table): zoom, "
        "pan, readout, stretches; offline, one file",
        description=(
            "One self-contained HTML file, no server, nothing loaded from the network: the "
            "elevation of every track (the passes of several files overlaid), the IRI per "
            "segment in the FHWA condition bands, the continuous IRI with its threshold, and "
            "the stretches of localized roughness, must-grind bumps, filled gaps and "
            "exclusions, on one linked distance axis; zoom with the wheel or a box, pan with "
            "shift+drag or the arrow keys; the range and toggles are kept in the URL. A "
            "survey table (roadprofile survey: .parquet, or .csv) gives a network overview: "
            "a strip per section in the condition bands, the worst segments, km per band."
        ),
    )
    view.add_argument(
        "paths", nargs="+", metavar="FILE",
        help="profile files or directories, or - (or one survey table: .parquet, .csv)",
    )
    view.add_argument(
        "-o", "--output", default=DEFAULT_OUTPUT, metavar="FILE.html", help="the page to write"
    )
    view.add_argument(
        "--open", action="store_true", help="open the page in the web browser once written"
    )
    view.add_argument("--title", help="heading of the page (default: the files' names)")
    # None when not given: the library's defaults; a survey table (whose segments are the
    # survey's) refuses them
    view.add_argument(
        "--segment", dest="segment_length", type=DISTANCE, metavar="LENGTH",
        help=f"IRI reporting segment (default: {segment_default()})",
    )
    view.add_argument(
        "--base-length", type=DISTANCE, metavar="LENGTH",
        help="base length of the continuous IRI (default: 25 ft)",
    )
    view.add_argument(
        "--threshold",
        help="localized-roughness threshold of the continuous IRI, with its unit "
        "(e.g. '2.5 m/km', '160 in/mi'; set your specification's; default 160 in/mi)",
    )
    add_read_options(view)
    add_pair_options(view)
    add_exclusion_options(view)
    view.set_defaults(handler=run)
    return view


def run(args: argparse.Namespace) -> ExitStatus:
    """``view``: read the files (or the survey table), write the page, say where."""
    import webbrowser
    from pathlib import Path

    import roadprofile as rp
    from roadprofile.app.analysis import assumed_units_note
    from roadprofile.app.view import view_files
    from roadprofile.app.view.network import is_survey_table

    tables = [path for path in args.paths if is_survey_table(path)]
    if tables:
        if len(args.paths) > 1:
            raise UsageError(
                f"FILE: {tables[0]} is a survey table; give it alone (one network per view)"
            )
        inputs.refuse_read_options(args, "with a survey table")
        for dest, option in _PROFILE_OPTIONS.items():
            if getattr(args, dest) is not None:
                raise UsageError(
                    f"{option}: only used when profiles are read, not with a survey table "
                    "(its segments and IRI are the survey's)"
                )
        output = rp.view(tables[0], args.output, title=args.title, units=args.system)
    else:
        files = exclusions.apply(args, inputs.read_tracks(args))
        notes = [
            assumed_units_note(label if len(tracks) == 1 else f"{label} {channel}", profile)
            for label, _, tracks in files
            for channel, profile in tracks.items()
        ]
        tell("view", [n for n in notes if n], [])
        output = view_files(
            files,
            args.output,
            title=args.title,
            units=args.system,
            **{name: getattr(args, name) for name in _PROFILE_OPTIONS
               if getattr(args, name) is not None},
            pairs=[inputs.pair(args, tracks) for _, _, tracks in files],
        )
    size = Path(output).stat().st_size
    print(f"roadprofile view: wrote {output} ({size / 1e6:.2f} MB)")
    if args.open:
        webbrowser.open(Path(output).resolve().as_uri())
    return ExitStatus.OK

