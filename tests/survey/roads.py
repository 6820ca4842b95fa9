"""Roads the survey's tests make: two tracks of one file, synthesized."""

import warnings

import roadprofile as rp


def two_tracks(length, seed):
    """LEFT (class B) and RIGHT (class C) of `length` [m] at 0.25 m, from `seed`."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        left = rp.synthesize("B", length=length, dx=0.25, seed=seed)
        right = rp.synthesize("C", length=length, dx=0.25, seed=seed + 100)
    return left.derive(name="LEFT", step="left"), right.derive(name="RIGHT", step="right")
