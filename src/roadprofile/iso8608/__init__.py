"""ISO 8608 road classes: the class table, the fitted PSD Gd(n0) (n/n0)^-w, the class letter.

`classes` gives the table A-H, `fit` the level (and slope) fitted to a PSD over the band
0.011-2.83 cycles/m with its 95 % interval, `classify` the letter; `model` the fitted form;
`expected_iri` the mean IRI of a Gaussian road of a given spectrum, `gd_from_iri` the reverse.
"""

from roadprofile.iso8608.fitting import *  # noqa: F403
from roadprofile.iso8608.fitting import __all__  # noqa: F401
