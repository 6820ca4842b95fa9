"""Write the outputs of every case of ``cases.py`` to ``expected/``.

Run before a refactor (``python tests/snapshots/record.py``); the test
``test_outputs_unchanged.py`` then shows that the outputs stay byte-identical.
Re-record only when an output is meant to change, and say so in the commit.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cases import CASES, record  # noqa: E402

if __name__ == "__main__":
    for name in sys.argv[1:] or CASES:
        record(name)
        print(name)
