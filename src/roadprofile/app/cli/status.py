"""The exit status of the ``roadprofile`` command: one enumeration, every code it returns."""

from __future__ import annotations

import enum

__all__ = ["ExitStatus"]


class ExitStatus(enum.IntEnum):
    """What the exit code of a ``roadprofile`` command says.

    ``OK`` 0: done. ``INTERNAL`` 1: a bug of ours (one line on stderr). ``BAD_INPUT`` 2:
    bad input or options (one line on stderr). ``SOME_FAILED`` 3: ``survey`` wrote its
    table, but some files are error rows. ``INTERRUPTED`` 130 (128 + SIGINT, as a shell
    reports it): stopped by Ctrl-C (one line on stderr).
    """

    OK = 0
    INTERNAL = 1
    BAD_INPUT = 2
    SOME_FAILED = 3
    INTERRUPTED = 130
