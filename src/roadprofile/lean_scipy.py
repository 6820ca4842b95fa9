"""scipy imported without the numpy submodules its array-API layer copies but never uses.

scipy (1.17, as measured) wraps numpy in a copy of the ``array_api_compat`` package, whose
numpy namespace is made by ``from numpy import *`` and a look at every name of
``dir(numpy)``. numpy loads several of its submodules only when first asked for
(``numpy.f2py``, ``numpy.testing``, ``numpy.polynomial``, ...), so that copy imports them
all, in every process that imports scipy: the Fortran wrapper generator (75 ms) and the
test helpers (76 ms) above all, which no computation of this library calls. After numpy
and pandas, scipy's import took 0.22-0.44 s with them and 0.15-0.29 s without, on a 2-core
machine (issue 19).

Imported, this module imports `scipy.special` (and so scipy's array-API layer) while each
of numpy's submodules that is not yet imported stands in numpy's namespace as a
placeholder that imports the real submodule when one of its attributes is first asked for.
Afterwards numpy's namespace is as it was: ``numpy.testing`` and the others load on first
use, as numpy means them to. Only the copy scipy keeps holds the placeholders, which hand
every attribute on to the real submodule. In a process that has imported scipy already,
importing this does nothing more. The survey workers' fork server imports it before
scipy (`roadprofile.survey.startup.WORKER_MODULES`). It has nothing to offer a caller.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types

__all__: list[str] = []

#: The scipy module imported while numpy's submodules are placeholders: the one a worker
#: needs (the ISO 8608 fit's intervals), which imports scipy's array-API layer.
SCIPY_MODULE = "scipy.special"


class _OnFirstUse(types.ModuleType):
    """A numpy submodule not yet imported: the real one is imported when an attribute of
    this is first asked for, and gives it."""

    def __getattr__(self, name: str):
        return getattr(importlib.import_module(self.__name__), name)


def _unloaded_submodules(numpy) -> list[str]:
    """The names in ``numpy.__all__`` of submodules numpy has not imported yet (those its
    module ``__getattr__`` would import)."""
    names = []
    for name in getattr(numpy, "__all__", ()):
        full = f"numpy.{name}"
        if name in vars(numpy) or full in sys.modules:
            continue
        try:
            found = importlib.util.find_spec(full) is not None
        except (ImportError, ValueError):
            found = False
        if found:
            names.append(name)
    return names


def _import() -> None:
    if SCIPY_MODULE in sys.modules:
        return
    import numpy

    placeholders = {name: _OnFirstUse(f"numpy.{name}") for name in _unloaded_submodules(numpy)}
    for name, placeholder in placeholders.items():
        setattr(numpy, name, placeholder)
    try:
        importlib.import_module(SCIPY_MODULE)
    finally:
        for name, placeholder in placeholders.items():
            if vars(numpy).get(name) is placeholder:
                delattr(numpy, name)


_import()
