"""``python -m roadprofile``: the same as the ``roadprofile`` command."""

import sys

from roadprofile.command import main

sys.exit(main())
