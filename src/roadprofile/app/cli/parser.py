"""The parser of the ``roadprofile`` command: every subcommand and its options.

The option groups several commands share are defined once, in
`roadprofile.app.cli.option_groups`; choices and defaults come from
`roadprofile.app.cli.options`. Each subcommand's handler is the ``run`` of its module.
"""

from __future__ import annotations

import argparse

from roadprofile.app.cli import analyze as analyze_command
from roadprofile.app.cli import certify as certify_command
from roadprofile.app.cli import classify as classify_command
from roadprofile.app.cli import faulting as faulting_command
from roadprofile.app.cli import grind as grind_command
from roadprofile.app.cli import iri as iri_command
from roadprofile.app.cli import ride as ride_command
from roadprofile.app.cli import smoothness as smoothness_command
from roadprofile.app.cli import survey as survey_command
from roadprofile.app.cli import synth as synth_command
from roadprofile.app.cli import view as view_command
from roadprofile.app.cli.lengths import DISTANCE, HEIGHT, SEGMENT, Length, length_help
from roadprofile.app.cli.option_groups import (
    HelpFormatter,
    add_analysis_options,
    add_channel_and_gaps,
    add_exclusion_options,
    add_pair_options,
    add_read_options,
    add_report_file,
    add_report_options,
    add_ride_options,
    add_track_options,
    add_tyre_option,
    add_units,
    subparser,
)
from roadprofile.app.cli.options import (
    AGGREGATES,
    CRG_DATA_FORMATS,
    DETREND_DEFAULT_HELP,
    DISTRIBUTIONS,
    FORMATS,
    IRI_SPEED_KMH,
    SYNTHESIS_METHODS,
    SYNTHETIC_DX_M,
)
from roadprofile.app.cli.wording import OneLineParser
from roadprofile.app.smoothness import DEFAULT_THRESHOLD

__all__ = ["build_parser"]


def build_parser() -> argparse.ArgumentParser:
    from roadprofile import __version__

    parser = OneLineParser(
        prog="roadprofile",
        description="Road profiles: passes, detrending, statistics, ISO 8608, IRI, ride.",
        epilog="PATH or FILE '-' reads standard input (its format from the content, as for a "
        "file, unless --format says). "
        "Exit status: 0 done, 2 bad input (one line on stderr), 1 an internal error, "
        "130 interrupted (Ctrl-C, one line). " + length_help() + ".",
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    analyze = subparser(
        sub,
        "analyze",
        help="read, align, average, detrend and describe the passes of a section",
        description=(
            "Read the passes (files, directories or '-'; none: the bundled walking-profiler "
            "passes), align and average them, detrend, and print their statistics, ISO 8608 "
            "class, IRI and repeatability."
        ),
    )
    add_analysis_options(analyze)
    analyze.add_argument("--json", action="store_true", help="print JSON instead of a table")
    analyze.add_argument(
        "--report",
        metavar="FILE.html",
        help="also write a self-contained HTML report (default: none)",
    )
    add_report_options(analyze)
    add_exclusion_options(analyze)
    analyze.set_defaults(handler=analyze_command.run_analyze)

    report = subparser(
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
    add_analysis_options(report)
    report.add_argument("-o", "--output", required=True, metavar="FILE.html", help="report file")
    report.add_argument(
        "--json", action="store_true", help="print the analysis as JSON (with the report path)"
    )
    report.add_argument(
        "--view",
        metavar="FILE.html",
        help="also write the interactive viewer of the same profiles (roadprofile view), "
        "linked from the report (default: none)",
    )
    add_report_options(report)
    add_exclusion_options(report)
    report.set_defaults(handler=analyze_command.run_report)

    synth = subparser(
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
    synth.add_argument(
        "--length", type=DISTANCE, required=True, metavar="LENGTH", help="road length [m]"
    )
    synth.add_argument(
        "--dx", type=DISTANCE, required=True, metavar="LENGTH", help="sample spacing [m]"
    )
    synth.add_argument(
        "--seed", type=int, help="random seed (default: drawn, 53 bits, and reported)"
    )
    synth.add_argument(
        "--method", choices=tuple(SYNTHESIS_METHODS), default="ifft", help="generator"
    )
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
        choices=CRG_DATA_FORMATS,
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
        choices=DISTRIBUTIONS,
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
    add_track_options(
        synth,
        "make two correlated wheel tracks, left and right: the channels LEFT/RIGHT of "
        "one ERD, or two long sections of one OpenCRG at +-track-width/2 (not csv)",
    )
    synth.add_argument("--json", action="store_true", help="print the summary as JSON")
    synth.set_defaults(handler=synth_command.run)

    classify = subparser(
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
    add_read_options(classify, systems=False)
    classify.add_argument("--json", action="store_true", help="print JSON instead of text")
    classify.set_defaults(handler=classify_command.run)

    iri = subparser(
        sub,
        "iri",
        help="International Roughness Index (ASTM E1926) of profile files",
        description="IRI [m/km] overall and, with --segment, per fixed interval, each with "
        "its FHWA rating (good / fair / poor).",
    )
    iri.add_argument("paths", nargs="+", metavar="FILE", help="profile files, or -")
    iri.add_argument(
        "--segment", type=DISTANCE, metavar="LENGTH",
        help="interval length, e.g. 0.1mi or 100m (default: none)",
    )
    iri.add_argument(
        "--speed", type=float, default=IRI_SPEED_KMH, help="simulation speed [km/h]"
    )
    add_read_options(iri)
    add_pair_options(iri)
    add_exclusion_options(iri)
    iri.add_argument("--json", action="store_true", help="print JSON instead of text")
    iri.set_defaults(handler=iri_command.run)

    smooth = subparser(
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
        "--segment", type=DISTANCE, default=SEGMENT, metavar="LENGTH",
        help=f"reporting segment (default: {SEGMENT})",
    )
    smooth.add_argument(
        "--base-length", type=DISTANCE, default=Length("25 ft"), metavar="LENGTH",
        help="base length of the continuous IRI",
    )
    smooth.add_argument(
        "--threshold", default=DEFAULT_THRESHOLD,
        help="localized-roughness threshold of the continuous IRI, with its unit "
        "(e.g. '2.5 m/km', '160 in/mi'; set your specification's)",
    )
    smooth.add_argument(
        "--blanking-band", type=HEIGHT, metavar="LENGTH",
        help="profilograph blanking band, a height: a bare number is in m, or with --units "
        "us in inches (default: 0.2 in, 5.08 mm)",
    )
    add_read_options(smooth)
    add_pair_options(smooth)
    add_exclusion_options(smooth)
    smooth.add_argument("--json", action="store_true", help="print JSON instead of tables")
    smooth.set_defaults(handler=smoothness_command.run)
    grind_command.add_parser(sub)

    certify = subparser(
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
        "--aggregate", choices=AGGREGATES, default=AGGREGATES[0],
        help="how the pairs' scores are reduced to one",
    )
    certify.add_argument(
        "--max-shift", type=DISTANCE, default=Length("2 m"), metavar="LENGTH",
        help="largest shift of a run, or of --reference, from the first run (two runs "
        "may lie twice as far apart)",
    )
    certify.add_argument(
        "--min-overlap",
        type=DISTANCE,
        default=Length("100 m"),
        metavar="LENGTH",
        help="least length every pair must share once synchronised",
    )
    certify.add_argument(
        "--segment", dest="segment_length", type=DISTANCE, metavar="LENGTH",
        help="also each run's IRI per interval of this length, e.g. 0.1mi (default: none; "
        "with --report, as analyze's --iri-segment)",
    )
    add_read_options(certify)
    certify.add_argument("--json", action="store_true", help="print JSON instead of a table")
    add_report_file(certify, "the runs overlaid, the cross-correlations, the IRIs, the verdict")
    certify.set_defaults(handler=certify_command.run)

    ride = subparser(
        sub,
        "ride",
        help="half-car speed sweep: body motion, suspension, tyre load, ISO 2631-1 comfort",
        description=(
            "Drive the half-car (the paper's Table 1, or --car FILE) over a road (the passes "
            "of PATH, averaged: files, a directory, -; --class; or by default the averaged "
            f"bundled passes), detrended as analyze does by default ({DETREND_DEFAULT_HELP}), "
            "at each speed. Each track of a multi-channel file is driven; LEFT and RIGHT (or "
            "--left/--right) as the wheel paths, side by side."
        ),
    )
    ride.add_argument(
        "paths",
        nargs="*",
        metavar="PATH",
        help="profile files (passes, averaged), directories or - (default: the bundled "
        "passes, averaged)",
    )
    add_ride_options(ride)
    add_tyre_option(ride)
    ride.add_argument(
        "--class",
        dest="road_class",
        metavar="CLASS",
        help="synthesise an ISO 8608 road instead (default: none)",
    )
    ride.add_argument(
        "--length", type=DISTANCE, metavar="LENGTH",
        help="synthetic road length [m] (default: 1000, with --class)",
    )
    ride.add_argument(
        "--dx",
        type=DISTANCE,
        metavar="LENGTH",
        help=f"spacing [m]: of the synthetic road (default {SYNTHETIC_DX_M:g}), or to resample "
        "a PATH to (default: as read)",
    )
    ride.add_argument("--seed", type=int, help="synthetic road seed (default: 1, with --class)")
    add_track_options(
        ride,
        "with --class, drive each wheel path of two correlated synthetic tracks, left and "
        "right, as for a two-track file (default: one track)",
    )
    add_units(ride, systems=False)
    ride.add_argument(
        "--format", choices=FORMATS, help="file format (default: from the content, of - too)"
    )
    # ride's own default: a file of LEFT and RIGHT is both tracks (not "the only channel")
    add_channel_and_gaps(
        ride,
        channel_help="one channel of a multi-channel file, by name or 0-based index, the one "
        "track driven (default: every channel, each driven; LEFT and RIGHT, or --left/--right, "
        "side by side)",
    )
    add_pair_options(ride, "of a file of several channels", "; the car drives each wheel path")
    ride.add_argument("--json", action="store_true", help="print JSON instead of a table")
    ride.set_defaults(handler=ride_command.run)

    survey = subparser(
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
        "column; optional section, lane, direction, start_m, channel, exclusions "
        "('1200-1350:bridge; 1800-1900:rail'), exclusions_file (a CSV as --exclusions))",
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
        "--segment", type=DISTANCE, default=SEGMENT, metavar="LENGTH",
        help=f"reporting segment (default: {SEGMENT})",
    )
    survey.add_argument(
        "--class-window", type=DISTANCE, default=Length("1 km"), metavar="LENGTH",
        help="window the ISO 8608 class is fitted over; a segment gets its window's",
    )
    survey.add_argument(
        "--resume", action="store_true",
        help="reuse the parts an interrupted survey left beside the output (default: start "
        "afresh)",
    )
    survey.add_argument("--allow-outside", action="store_true", help="read manifest paths "
                        "outside the manifest's folder (default: such a line is an error row)")
    add_read_options(survey)
    add_exclusion_options(survey)  # for every file, with its manifest line's
    survey.add_argument("--json", action="store_true", help="print the summary as JSON")
    survey.set_defaults(handler=survey_command.run)
    faulting_command.add_parser(sub)
    view_command.add_parser(sub)
    return parser
