"""`roadprofile.coherence` is `roadprofile.synthesis.coherence`, the same module object:
the public path of `rp.coherence` for ``import roadprofile.coherence``.
"""

import sys
from importlib import import_module

sys.modules[__name__] = import_module("roadprofile.synthesis.coherence")
