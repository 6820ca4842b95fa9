"""roadprofile: longitudinal road profiles, from field files to ISO 8608 and IRI.

The public names are re-exported here. They load on first use (PEP 562), so
``import roadprofile`` stays fast and never imports matplotlib or statsmodels.
"""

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
    "repeatability": "roadprofile.passes",
    "detrend": "roadprofile.detrending",
    "describe": "roadprofile.stats",
    "histogram": "roadprofile.stats",
    "ProfileStats": "roadprofile.stats",
    "psd": "roadprofile.spectrum",
    "Spectrum": "roadprofile.spectrum",
    "synthesize": "roadprofile.synthesis",
    "synthesize_sections": "roadprofile.sections",
    "add_event": "roadprofile.events",
    "synthesize_tracks": "roadprofile.tracks",
    "iri": "roadprofile.smoothness.iri",
    "hri": "roadprofile.smoothness.iri",
    "mri": "roadprofile.smoothness.iri",
    "ride_number": "roadprofile.smoothness.ridenumber",
    "certify": "roadprofile.smoothness.certification",
    "profile_index": "roadprofile.smoothness.profilograph",
    "straightedge": "roadprofile.smoothness.straightedge",
    "iri_continuous": "roadprofile.smoothness.continuous",
    "localized_roughness": "roadprofile.smoothness.continuous",
    "survey": "roadprofile.surveying",
}
# public submodules, reached as attributes (rp.iso8608.fit, rp.plot.psd, ...)
_SUBMODULES = ("iso8608", "plot", "datasets", "coherence")

__all__ = ["Profile", "ProfileError", *_EXPORTS, *_SUBMODULES]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(_EXPORTS[name]), name)
    elif name in _SUBMODULES:
        value = import_module(f"roadprofile.{name}")
    else:
        raise AttributeError(f"module 'roadprofile' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
