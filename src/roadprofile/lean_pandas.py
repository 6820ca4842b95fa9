"""pandas imported for a survey worker: its C parser and frames, without pyarrow.

pandas imports pyarrow when it is installed (to back its string columns and Arrow dtypes
with it): 0.06-0.12 s of the survey workers' fork server's start on a 2-core machine
(issue 19), which comes before any file is surveyed. A worker reads numbers: the columns
of its profiles, with pandas' C parser, and sends back rows of numbers and Python strings
(`roadprofile.survey.table.Block`), never a pandas or Arrow object. The survey's table is
made and written (Parquet needs pyarrow) by the survey's own process, whose pandas is as
ever.

Imported first, this module imports pandas while ``import pyarrow`` fails, as where
pyarrow is not installed: pandas then keeps its string columns in Python objects, as it
documents for that case. Afterwards pyarrow can be imported as ever; the pandas of this
process goes on as imported without it. In a process that has imported pandas already,
importing this does nothing more. The fork server of the ``roadprofile`` command's survey
workers imports it (`roadprofile.survey.startup.COMMAND_WORKER_MODULES`), not that of a
script's `rp.survey`, whose later pools of its own share it. It has nothing to offer a
caller.
"""

from __future__ import annotations

import sys

__all__: list[str] = []

_ARROW = "pyarrow"


def _import() -> None:
    if "pandas" in sys.modules:
        return
    blocked = _ARROW not in sys.modules
    if blocked:
        sys.modules[_ARROW] = None  # an ImportError, as pandas expects without pyarrow
    try:
        import pandas  # noqa: F401
    finally:
        if blocked and sys.modules.get(_ARROW, ...) is None:
            del sys.modules[_ARROW]


_import()
