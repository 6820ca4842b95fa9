"""roadprofile: longitudinal road profiles, from field files to ISO 8608 and IRI.

The public names are re-exported here. They load on first use (PEP 562), so
``import roadprofile`` imports nothing heavy, not even numpy: the ``roadprofile``
command starts its workers before numpy loads (`roadprofile.command`).
"""

from roadprofile.lazy import lazy_package as _lazy_package

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS = {
    "Profile": "roadprofile.profile",
    "ProfileError": "roadprofile.profile",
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
    "grinding_plan": "roadprofile.smoothness.grinding",
    "Grinder": "roadprofile.smoothness.grinder",
    "faulting": "roadprofile.smoothness.faulting",
    "survey": "roadprofile.survey.network",
    "exclude": "roadprofile.smoothness.exclusions",
    "view": "roadprofile.app.view",
}
# public submodules, reached as attributes (rp.iso8608.fit, rp.plot.psd, ...) -> module
_SUBMODULES = {
    "iso8608": "roadprofile.iso8608",
    "plot": "roadprofile.plot",
    "datasets": "roadprofile.datasets",
    "exclusions": "roadprofile.smoothness.exclusions",
    "coherence": "roadprofile.synthesis.coherence",  # also imported as roadprofile.coherence
}

__all__ = [*_EXPORTS, *_SUBMODULES]


_lazy_package(__name__, _EXPORTS, _SUBMODULES)
