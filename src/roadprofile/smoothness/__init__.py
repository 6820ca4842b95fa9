"""Smoothness of a road profile: IRI, MRI/HRI, Ride Number, profilograph, straightedge.

The quarter car is written once (`quartercar`); the public names are re-exported by `roadprofile`.
"""

import functools

__all__ = ["one_run_per_road"]


def one_run_per_road(function):
    """Decorate an analysis so that, while it runs, the quarter car runs once per road.

    Every statistic of a wheel path (IRI overall and per segment, continuous IRI,
    localized roughness, MRI/HRI) then shares one run of the quarter car for each road and
    set of parameters (`quartercar.shared_runs`); the numbers are those of separate runs.
    """

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        from roadprofile.smoothness import quartercar  # here: scipy loads when it is needed

        with quartercar.shared_runs():
            return function(*args, **kwargs)

    return wrapper
