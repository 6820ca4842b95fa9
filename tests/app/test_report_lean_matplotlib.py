"""matplotlib as the figure workers' fork server imports it
(`roadprofile.app.report.lean_matplotlib`): without the 3D toolkit and the generated
property docstrings while it imports, as ever afterwards, and drawing the same pixels."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"

_DRAW = """
import hashlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
fig = Figure(figsize=(4, 3), dpi=72)
FigureCanvasAgg(fig)
ax = fig.subplots()
ax.loglog(np.arange(1.0, 50.0), np.arange(1.0, 50.0) ** -2.0, label="PSD")
ax.set_title("title"); ax.legend()
fig.canvas.draw()
print(hashlib.sha256(bytes(fig.canvas.buffer_rgba())).hexdigest())
"""


def _run(code: str) -> list[str]:
    # -W error: a warning (matplotlib's, for the toolkit it could not import) fails
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", code],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(SRC)),
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


def test_imported_without_the_3d_toolkit_and_then_as_ever():
    lines = _run(
        "import sys\n"
        "import roadprofile.app.report.lean_matplotlib\n"
        "import matplotlib.artist, matplotlib.figure, matplotlib.backends.backend_agg\n"
        "print('mpl_toolkits.mplot3d' in sys.modules)\n"
        "print(matplotlib.artist.kwdoc.__name__)\n"
        "from mpl_toolkits.mplot3d import Axes3D\n"  # still importable afterwards
        # an artist class made afterwards: its set() lists its properties, as ever
        "class Mine(matplotlib.artist.Artist):\n"
        "    def set_thickness_mm(self, value): pass\n"
        "print('thickness_mm' in Mine.set.__doc__)\n"
    )
    assert lines == ["False", "kwdoc", "True"]


def test_draws_the_same_pixels_as_matplotlib_imported_as_ever():
    lean = _run("import roadprofile.app.report.lean_matplotlib\n" + _DRAW)
    plain = _run(_DRAW)
    assert lean == plain
