"""``roadprofile certify``: certify a profiler from repeated runs (AASHTO R 56 style)."""

from __future__ import annotations

import argparse

from roadprofile.app.cli import inputs
from roadprofile.app.cli.output import tell
from roadprofile.app.cli.status import ExitStatus

__all__ = ["run"]


def run(args: argparse.Namespace) -> ExitStatus:
    """``certify``: the criteria, pairs and verdict; exit 0 whether it passes or not."""
    import roadprofile as rp
    from roadprofile.app import documents, text
    from roadprofile.app.analysis import assumed_units_note, labelled, pass_labels

    runs, sources = inputs.read_inputs(args.paths, args)
    labels = pass_labels(sources)
    runs = [labelled(p, label) for p, label in zip(runs, labels, strict=True)]
    reference, notes = None, []
    if args.reference is not None:
        reference = inputs.read_one(args.reference, args)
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
    tell("certify", assumed, ())
    body = result.to_dict(units=args.system)
    if args.json:
        print(documents.dumps(documents.certify_document(body, notes=notes)))
        return ExitStatus.OK
    print(text.certify_text(result, body))
    return ExitStatus.OK
