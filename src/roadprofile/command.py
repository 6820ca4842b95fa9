"""The ``roadprofile`` command: the console script and ``python -m roadprofile``.

A survey's workers, or a report's figure workers, are started before the command line is
even imported (`roadprofile.survey.startup.start_workers_for`,
`roadprofile.app.figure_workers.start_for`), so that their imports run beside the
command's; then the command runs (`roadprofile.app.cli.main`).
"""

import sys

__all__ = ["main"]


def main() -> int:
    """Run the ``roadprofile`` command on ``sys.argv``; returns the exit code."""
    if sys.argv[1:2] == ["survey"]:  # its workers start importing now, beside the parsing
        from roadprofile.survey.startup import start_workers_for

        start_workers_for(sys.argv[1:])
    elif sys.argv[1:2] in (["report"], ["analyze"]):  # the figures' workers, likewise
        from roadprofile.app.figure_workers import start_for

        start_for(sys.argv[1:])
    from roadprofile.app.cli import main as run

    return run()
