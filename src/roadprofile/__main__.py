"""``python -m roadprofile``: the same as the ``roadprofile`` command."""

import sys

if sys.argv[1:2] == ["survey"]:  # its workers start importing now, beside the parsing
    from roadprofile.survey.pool import start_workers_for

    start_workers_for(sys.argv[1:])

from roadprofile.app.cli import main  # noqa: E402

sys.exit(main())
