"""Public names that load on first use (PEP 562), for `roadprofile` and `vehicle` alike."""

import sys
import types
from collections.abc import Mapping
from importlib import import_module


class LazyPackage(types.ModuleType):
    """A package module on which importing a submodule never binds it over a function.

    The import system sets ``package.name`` (the submodule) on the package when
    ``package.name`` is first imported, whoever imports it; a public function of the same
    name (``roadprofile.survey``, ``vehicle.simulate``) would then be shadowed. This refuses
    that binding, and the name resolves to the function through the package's
    ``__getattr__``. The public names are the package's ``_EXPORTS``.
    """

    def __setattr__(self, name, value):
        if (
            isinstance(value, types.ModuleType)
            and name in vars(self).get("_EXPORTS", ())
            and value.__name__ == f"{self.__name__}.{name}"
        ):
            return
        super().__setattr__(name, value)


def lazy_package(name: str, exports: Mapping[str, str], submodules: Mapping[str, str]) -> None:
    """Give the package `name` its ``__getattr__`` and ``__dir__`` and make it a `LazyPackage`.

    Parameters
    ----------
    name : str
        The package (``__name__`` of its ``__init__``), already in ``sys.modules``; its
        ``__all__`` lists the public names and its ``_EXPORTS`` is `exports`.
    exports : mapping
        Public name -> the module that defines it, imported on the name's first use.
    submodules : mapping
        Attribute -> the module it is, imported on the attribute's first use.
    """
    package = sys.modules[name]
    namespace = vars(package)

    def __getattr__(attribute):
        if attribute in exports:
            value = getattr(import_module(exports[attribute]), attribute)
        elif attribute in submodules:
            value = import_module(submodules[attribute])
        else:
            raise AttributeError(f"module {name!r} has no attribute {attribute!r}")
        namespace[attribute] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(namespace["__all__"]))

    package.__getattr__ = __getattr__
    package.__dir__ = __dir__
    package.__class__ = LazyPackage
