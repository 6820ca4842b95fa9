"""``roadprofile classify``: the ISO 8608 class of each track of profile files."""

from __future__ import annotations

import argparse
import warnings

from roadprofile.app.cli import inputs
from roadprofile.app.cli.output import tell
from roadprofile.app.cli.status import ExitStatus

__all__ = ["run"]


def run(args: argparse.Namespace) -> ExitStatus:
    """``classify``: a line (or JSON row) per track: class, Gd(n0) and CI, w, IRI."""
    from roadprofile.app import documents, text
    from roadprofile.app.roughness import classify

    inputs.refuse_us(args)
    with warnings.catch_warnings(record=True) as caught:  # the reader's become notes
        warnings.simplefilter("always")
        files = inputs.read_tracks(args)
    read = [str(w.message) for w in caught]
    result = classify(files, fit_w=args.fit_w, band=tuple(args.band), notes=read)
    tell("classify", result.assumed, result.warnings)
    if args.json:
        print(documents.dumps(documents.classify_document(result)))
        return ExitStatus.OK
    for track in result.tracks:
        print(text.fit_line(track))
    for note in result.notes:
        print(f"note: {note}")
    return ExitStatus.OK
