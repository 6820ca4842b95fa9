"""matplotlib imported for drawing only, by the figure workers' fork server: 0.3 s, not 0.55.

Imported by the fork server (`roadprofile.app.figure_workers.FIGURE_MODULES`) before
anything else of matplotlib, it imports the figure and its Agg canvas
(`matplotlib.figure`, `matplotlib.backends.backend_agg`) without two things a figure
never uses, which were 45 % of that import (issue 19):

- the 3D toolkit (``mpl_toolkits.mplot3d``, 0.14 s), which ``matplotlib.projections``
  imports to register the ``"3d"`` projection: the report has no 3D axes;
- the list of settable properties each artist class writes into its ``set`` docstring,
  and each plotting function into its own (``matplotlib.artist.kwdoc``, 0.15 s): help
  text, never read by a process that only draws. The artists, their setters and
  ``set``'s signature are as ever; only those docstrings are shorter.

Both hold only while these modules are imported: modules imported afterwards have their
full docstrings, and the toolkit can be imported as ever. In a process that has imported
matplotlib already, importing this does nothing more. It has nothing to offer a caller.
"""

from __future__ import annotations

import sys
import warnings

__all__: list[str] = []

_TOOLKIT = "mpl_toolkits.mplot3d"
# what matplotlib.projections warns when the toolkit cannot be imported
_NO_TOOLKIT = "Unable to import Axes3D"


def _import() -> None:
    if "matplotlib.figure" in sys.modules:
        import matplotlib.backends.backend_agg  # noqa: F401

        return
    import matplotlib.artist

    kwdoc = matplotlib.artist.kwdoc
    blocked = _TOOLKIT not in sys.modules
    if blocked:
        sys.modules[_TOOLKIT] = None  # an ImportError, which matplotlib expects
    matplotlib.artist.kwdoc = _no_kwdoc
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_NO_TOOLKIT)
            import matplotlib.backends.backend_agg
            import matplotlib.figure  # noqa: F401
    finally:
        matplotlib.artist.kwdoc = kwdoc
        if blocked and sys.modules.get(_TOOLKIT, ...) is None:
            del sys.modules[_TOOLKIT]


def _no_kwdoc(artist) -> str:
    """No property list (`matplotlib.artist.kwdoc` in the docstrings)."""
    return ""


_import()
