"""Sphinx configuration of the roadprofile documentation.

Build: ``sphinx-build -W -b html docs docs/_build/html`` (or ``bash docs/build.sh``). The
pages run their examples while they build (``docs/_ext/runcode.py``), so every number shown
is what the library computes today.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent

# document the checkout's packages (also when an older copy is installed), and our extension
sys.path[:0] = [str(ROOT / "src"), str(DOCS / "_ext")]
# figures are drawn without a display; argparse help is wrapped at a fixed width
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ["COLUMNS"] = "92"

import pandas as pd  # noqa: E402

import roadprofile  # noqa: E402

# files the pages' commands write for the reader (an example report) are copied here and
# published at the root of the HTML output
GENERATED = DOCS / "_build" / "generated"
shutil.rmtree(GENERATED, ignore_errors=True)
(GENERATED / "extra").mkdir(parents=True)
runcode_root = str(ROOT)
runcode_extra_dir = str(GENERATED / "extra")
html_extra_path = [runcode_extra_dir]

project = "roadprofile"
author = "roadprofile developers"
copyright = "roadprofile developers"
release = roadprofile.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "runcode",
]

exclude_patterns = ["_build", "_ext", "Thumbs.db", ".DS_Store"]
templates_path: list[str] = []
root_doc = "index"

# `name` in docstrings and pages links to the object where one exists, else shows as code
default_role = "py:obj"
nitpicky = False

# -- formulas: MathJax from the HTML output itself, no network ---------------------------
# The MathJax 3 files of the docs extra's sphinx-mathjax-offline package are published as
# static files (_static/mathjax/); the page loads _static/<mathjax_path>. The package's own
# Sphinx extension does the same but declares no parallel safety, which -W turns into an
# error under -j auto, so the files are used directly.
_mathjax_offline = importlib.util.find_spec("sphinx-mathjax-offline")
if _mathjax_offline is None or _mathjax_offline.origin is None:
    raise RuntimeError('the docs need sphinx-mathjax-offline: pip install ".[docs]"')
MATHJAX_STATIC = Path(_mathjax_offline.origin).parent / "static"
mathjax_path = "mathjax/tex-chtml.js"

# -- autodoc / numpydoc ---------------------------------------------------------------
# members only where a page asks (automodule :members:); a default "members": False
# would override that request
autodoc_default_options = {"undoc-members": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the NumPy docstrings state types and units
# Off, and keep it off: preserving the source text of defaults makes autodoc set
# ``__signature__`` on the live function objects (``blanking_band=0.2 * IN`` as a text
# object), and the pages' examples run in this same process: code that reads a default
# through inspect.signature (``roadprofile smoothness`` reads profile_index's) then got the
# text, not the number, whenever an API page was read before the page (a sequential build).
# The signatures show the values, as the docstrings state them (``default 0.00508``).
# tests/test_docs.py builds an API entry and a command on one page to keep it so.
autodoc_preserve_defaults = False
autosummary_generate = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# -- HTML ----------------------------------------------------------------------------------
html_theme = "alabaster"
html_title = f"roadprofile {release}"
html_theme_options = {
    "description": "Road profiles: ISO 8608, IRI, half-car ride",
    "fixed_sidebar": True,
    "page_width": "1120px",
    "sidebar_width": "250px",
    # the text column is the page less the sidebar (basic's default caps it at 800px)
    "body_max_width": "none",
    "show_relbars": True,
}
html_sidebars = {"**": ["about.html", "navigation.html", "relations.html", "searchbox.html"]}
html_show_sourcelink = False
# _static/roadprofile.css: wide code outputs and tables scroll inside their block
html_static_path = ["_static", str(MATHJAX_STATIC)]
html_css_files = ["roadprofile.css"]

# -- pandas tables in the examples: as wide as the code blocks -----------------------------
pd.set_option("display.width", 92)
pd.set_option("display.max_columns", 30)


# -- page order ------------------------------------------------------------------------------
# No page's examples may depend on another page having run first (each page has its own
# namespace and scratch directory, see _ext/runcode.py). To check it, read the pages in
# another order: ROADPROFILE_DOCS_ORDER=reverse, or shuffle[:SEED] (default: sorted, as
# Sphinx reads them; the order of the toctree does not matter to the reading).
DOCS_ORDER = os.environ.get("ROADPROFILE_DOCS_ORDER", "")


def _reorder_pages(app, env, docnames: list[str]) -> None:
    if DOCS_ORDER == "reverse":
        docnames.reverse()
    elif DOCS_ORDER.startswith("shuffle"):
        import random

        seed = DOCS_ORDER.partition(":")[2] or "0"
        random.Random(int(seed)).shuffle(docnames)
    elif DOCS_ORDER:
        raise ValueError(
            f"ROADPROFILE_DOCS_ORDER={DOCS_ORDER!r}: expected reverse or shuffle[:SEED]"
        )
    if DOCS_ORDER:
        print(f"docs: reading {len(docnames)} pages in {DOCS_ORDER} order: {docnames[:3]} ...")


def setup(app):
    app.connect("env-before-read-docs", _reorder_pages)
