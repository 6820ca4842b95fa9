"""``roadprofile grind``: a corrective-grinding plan for one wheel path, and the road it leaves.

`add_parser` declares the subcommand; `run` reads the file, makes the plan with
`roadprofile.grinding_plan`, writes the ground profile (``-o``, any format by its suffix,
atomically) and prints the plan: `document` is its JSON, `plan_text` its table.
"""

from __future__ import annotations

import argparse
import dataclasses

from roadprofile.app.cli import inputs
from roadprofile.app.cli.lengths import DISTANCE, HEIGHT, SEGMENT, Length
from roadprofile.app.cli.option_groups import add_read_options, subparser
from roadprofile.app.cli.output import tell
from roadprofile.app.cli.status import ExitStatus
from roadprofile.app.smoothness import DEFAULT_THRESHOLD
from roadprofile.smoothness.grinder import Grinder

__all__ = ["add_parser", "document", "plan_text", "run"]

_DEFAULT = Grinder()
#: The grinder's options -> (its Grinder field, the option's type, its help).
_GRINDER_OPTIONS = {
    "wheelbase": (DISTANCE, "distance between the grinder's front and rear bogies"),
    "head_length": (DISTANCE, "length of the grinding head along the road"),
    "max_depth": (HEIGHT, "deepest cut the plan may make, a height (with --units us: in)"),
}


def add_parser(sub) -> argparse.ArgumentParser:
    """The ``grind`` subcommand's parser, its handler `run`."""
    grind = subparser(
        sub,
        "grind",
        help="plan corrective grinding: the cuts that bring the localized roughness under a "
        "threshold, and the ground profile",
        description=(
            "Find the stretches where the continuous IRI over --base-length exceeds "
            "--threshold (localized roughness), plan the shortest, shallowest cuts of a "
            "diamond grinder (its wheelbase and head rolling over the road) that bring each "
            "under it, print the cuts with the IRI per segment, localized roughness and "
            "must-grind bumps before and after, and write the ground profile (-o)."
        ),
    )
    grind.add_argument("path", metavar="FILE", help="a profile file, or -")
    grind.add_argument(
        "--threshold", default=DEFAULT_THRESHOLD,
        help="localized-roughness threshold of the continuous IRI, with its unit "
        "(e.g. '2.5 m/km', '160 in/mi'; set your specification's)",
    )
    grind.add_argument(
        "--base-length", type=DISTANCE, default=Length("25 ft"), metavar="LENGTH",
        help="base length of the continuous IRI",
    )
    grind.add_argument(
        "--segment", type=DISTANCE, default=SEGMENT, metavar="LENGTH",
        help=f"segment of the IRI reported before and after (default: {SEGMENT})",
    )
    for name, (kind, what) in _GRINDER_OPTIONS.items():
        grind.add_argument(
            f"--{name.replace('_', '-')}", type=kind, metavar="LENGTH",
            help=f"{what} (default: {getattr(_DEFAULT, name):g} m)",
        )
    grind.add_argument(
        "-o", "--output", metavar="FILE",
        help="write the ground profile (csv, erd, crg ... by the suffix) (default: none)",
    )
    add_read_options(grind, tracks=False)
    grind.add_argument("--json", action="store_true", help="print JSON instead of tables")
    grind.set_defaults(handler=run)
    return grind


def run(args: argparse.Namespace) -> ExitStatus:
    """``grind``: read, plan, write the ground profile, print the plan."""
    import roadprofile as rp
    from roadprofile.app import documents
    from roadprofile.app.analysis import assumed_units_note

    profile = inputs.read_one(args.path, args)
    label = profile.name or args.path
    sizes = {name: getattr(args, name) for name in _GRINDER_OPTIONS}
    grinder = rp.Grinder(**{k: v for k, v in sizes.items() if v is not None})
    plan = rp.grinding_plan(
        profile,
        threshold=args.threshold,
        base_length=args.base_length,
        grinder=grinder,
        segment_length=args.segment,
    )
    output = None if args.output is None else str(rp.write(plan.ground, args.output))
    notes = [n for n in (assumed_units_note(label, profile),) if n]
    tell("grind", notes, [])
    body = document(
        plan, label=label, source=args.path, output=output, threshold=args.threshold,
        units=args.system,
    )
    if args.json:
        print(documents.dumps(documents.envelope("grind", body, notes=notes)))
        return ExitStatus.OK
    print(plan_text(body))
    return ExitStatus.OK


# -- the views ------------------------------------------------------------------------------
def _rows(frame, units: str, heights=()) -> list[dict]:
    """A table as rows in `units`; a per-segment Series on an IntervalIndex gets
    ``start_`` and ``end_`` of each segment first."""
    import pandas as pd

    from roadprofile.unitsystem import convert

    frame = convert(frame, units, heights=heights)
    if isinstance(frame, pd.Series):
        unit = frame.index.name.rsplit("_", 1)[1]
        return [
            {f"start_{unit}": float(i.left), f"end_{unit}": float(i.right), frame.name: v}
            for i, v in zip(frame.index, frame.to_numpy().tolist(), strict=True)
        ]
    return frame.to_dict(orient="records")


def _stats(stats, units: str) -> dict:
    from roadprofile.app.units import quantity

    return {
        **dict([quantity("iri_m_per_km", stats.iri, units)]),
        "segments": _rows(stats.segments, units),
        "localized_roughness": _rows(stats.localized, units),
        "must_grind": _rows(stats.bumps, units, heights=["height_m"]),
    }


def document(
    plan, *, label: str, source: str, output: str | None, threshold, units: str = "si"
) -> dict:
    """The body of ``grind --json``: the settings (`threshold` as given), the cuts, the
    statistics before and after, the stretches left, in `units` (``"us"``: ft, in, in/mi; a
    depth is a height, in inches)."""
    from roadprofile.app.units import quantity

    cuts = plan.cuts
    grinder = {
        **dict(
            quantity(f"{name}_m", getattr(plan.grinder, name), units, height=name == "max_depth")
            for name in (field.name for field in dataclasses.fields(plan.grinder))
        )
    }
    totals = {
        "n_cuts": len(cuts),
        **dict([quantity("length_m", float(cuts["length_m"].sum()), units)]),
        **dict(
            [quantity("max_depth_m", float(cuts["depth_m"].max()) if len(cuts) else 0.0,
                      units, height=True)]
        ),
        "removed_m2": float(cuts["removed_m2"].sum()),
    }
    return {
        "units": units,
        "label": label,
        "source": source,
        "output": output,
        "settings": {
            "threshold": str(threshold),
            **dict([quantity("threshold_m_per_km", plan.threshold_m_per_km, units)]),
            **dict([quantity("base_length_m", plan.base_length_m, units)]),
            "grinder": grinder,
        },
        "fixed": plan.fixed,
        "cuts": _rows(cuts, units, heights=["depth_m"]),
        "totals": totals,
        "before": _stats(plan.before, units),
        "after": _stats(plan.after, units),
        "unfixed": _rows(plan.unfixed, units),
    }


#: The most rows a table of the text shows (--json lists them all).
MAX_ROWS = 20


def _table(rows: list[dict]) -> str:
    import pandas as pd

    if not rows:
        return "  (none)"
    text = pd.DataFrame(rows[:MAX_ROWS]).to_string(index=False, float_format=lambda v: f"{v:.4g}")
    if len(rows) > MAX_ROWS:
        text += f"\n  ... and {len(rows) - MAX_ROWS} more (--json lists them all)"
    return text


def plan_text(body: dict) -> str:
    """The plan as a line of settings, the cuts, and the statistics before and after."""
    s, t = body["settings"], body["totals"]
    unit = "m" if body["units"] == "si" else "ft"
    depth_unit = "m" if body["units"] == "si" else "in"
    iri = next(k for k in body["before"] if k.startswith("iri_"))
    iri_unit = iri.removeprefix("iri_").replace("_per_", "/")
    threshold = next(k for k in s if k.startswith("threshold_"))
    sizes = ", ".join(f"{k.rsplit('_', 1)[0]} {v:.4g}" for k, v in s["grinder"].items())
    verdict = (
        "every stretch is under the threshold"
        if body["fixed"]
        else f"{len(body['unfixed'])} stretches are left above it"
    )
    length = next(k for k in t if k.startswith("length_"))
    deepest = next(k for k in t if k.startswith("max_depth_"))
    lines = [
        f"roadprofile grind: {body['label']} ({body['source']})",
        f"  threshold {s['threshold']} ({s[threshold]:.4g} {iri_unit}) over "
        f"{next(v for k, v in s.items() if k.startswith('base_length_')):.4g} {unit}; "
        f"grinder ({unit}, depth {depth_unit}): {sizes}",
        f"  {t['n_cuts']} cuts, {t[length]:.4g} {unit} ground, deepest {t[deepest]:.4g} "
        f"{depth_unit}, {t['removed_m2']:.4g} m2 removed per metre of width; {verdict}",
    ]
    if body["output"]:
        lines.append(f"  ground profile written to {body['output']}")
    lines += ["", "Cuts:", _table(body["cuts"])]
    for when in ("before", "after"):
        stats = body[when]
        lines += [
            "",
            f"{when.capitalize()}: IRI {stats[iri]:.3f} {iri_unit}",
            "IRI per segment:",
            _table(stats["segments"]),
            "Localized roughness:",
            _table(stats["localized_roughness"]),
            "Must-grind bumps:",
            _table(stats["must_grind"]),
        ]
    return "\n".join(lines)
