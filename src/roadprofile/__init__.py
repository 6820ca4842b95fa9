"""roadprofile: longitudinal road profiles, from field files to ISO 8608 and IRI.

The public names are re-exported here. They load on first use (PEP 562), so
``import roadprofile`` stays fast and never imports matplotlib or statsmodels.
"""

import sys as _sys
import types as _types
from importlib import import_module

from roadprofile.profile import Profile, ProfileError

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS = {
    "read": "roadprofile.io",
    "read_channels": "roadprofile.io",
    "write": "roadprofile.io",
    "read_passes": "roadprofile.io",
    "align": "roadprofile.passes",
    "average": "roadprofile.passes",
    "repeatability": "roadprofile.repeatability",
    "detrend": "roadprofile.detrending",
    "describe": "roadprofile.stats",
    "histogram": "roadprofile.stats",
    "ProfileStats": "roadprofile.stats",
    "psd": "roadprofile.spectrum",
    "Spectrum": "roadprofile.spectrum",
    "synthesize": "roadprofile.synthesis.gaussian",
    "synthesize_sections": "roadprofile.synthesis.sections",
    "add_event": "roadprofile.synthesis.events",
    "synthesize_tracks": "roadprofile.synthesis.tracks",
    "iri": "roadprofile.smoothness.iri",
    "hri": "roadprofile.smoothness.iri",
    "mri": "roadprofile.smoothness.iri",
    "ride_number": "roadprofile.smoothness.ridenumber",
    "certify": "roadprofile.smoothness.certification",
    "profile_index": "roadprofile.smoothness.profilograph",
    "straightedge": "roadprofile.smoothness.straightedge",
    "iri_continuous": "roadprofile.smoothness.continuous",
    "localized_roughness": "roadprofile.smoothness.continuous",
    "survey": "roadprofile.survey.network",
}
# public submodules, reached as attributes (rp.iso8608.fit, rp.plot.psd, ...) -> module
_SUBMODULES = {
    "iso8608": "roadprofile.iso8608",
    "plot": "roadprofile.plot",
    "datasets": "roadprofile.datasets",
    "coherence": "roadprofile.synthesis.coherence",  # also imported as roadprofile.coherence
}

__all__ = ["Profile", "ProfileError", *_EXPORTS, *_SUBMODULES]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(_EXPORTS[name]), name)
    elif name in _SUBMODULES:
        value = import_module(_SUBMODULES[name])
    else:
        raise AttributeError(f"module 'roadprofile' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


class _Package(_types.ModuleType):
    """The package module: importing a subpackage never binds it over a function.

    The import system sets ``roadprofile.survey`` (the subpackage) on the package when
    ``roadprofile.survey`` is first imported, whoever imports it; the function
    `roadprofile.survey` would then be shadowed. This refuses that binding, and the name
    resolves to the function through `__getattr__` (as `vehicle` does for its own).
    """

    def __setattr__(self, name, value):
        if (
            isinstance(value, _types.ModuleType)
            and name in _EXPORTS
            and value.__name__ == f"{__name__}.{name}"
        ):
            return
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package
