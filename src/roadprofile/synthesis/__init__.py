"""Synthetic roads: Gaussian and Laplace, two correlated tracks, sections, events.

The public functions are `roadprofile.synthesize`, `synthesize_tracks`,
`synthesize_sections` and `add_event`; the coherence models are `roadprofile.coherence`.
"""
