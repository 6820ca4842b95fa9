"""The default IRI reporting interval of an analysis: the longest of a few round lengths
that gives enough intervals."""

from __future__ import annotations

__all__ = ["IRI_INTERVALS_M", "IRI_MIN_INTERVALS", "iri_interval"]

#: Interval lengths [m] the IRI is reported over by default (see `iri_interval`).
IRI_INTERVALS_M = (10.0, 20.0, 25.0, 50.0, 100.0, 200.0, 500.0, 1000.0)
#: Default number of IRI intervals at least (the interval is the longest that gives them).
IRI_MIN_INTERVALS = 8


def iri_interval(length: float) -> float:
    """Default IRI reporting interval [m] for a profile `length` [m] long.

    The longest of `IRI_INTERVALS_M` that gives at least `IRI_MIN_INTERVALS` intervals
    (10 m for a 150 m walking-profiler section, 100 m for a kilometre), and never less
    than the shortest.
    """
    fitting = [d for d in IRI_INTERVALS_M if d * IRI_MIN_INTERVALS <= length]
    return max(fitting) if fitting else IRI_INTERVALS_M[0]
