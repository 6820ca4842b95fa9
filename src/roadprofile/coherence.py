"""`roadprofile.coherence` is `roadprofile.synthesis.coherence` (the same module object)."""

import sys
from importlib import import_module

sys.modules[__name__] = import_module("roadprofile.synthesis.coherence")
