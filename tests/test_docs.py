"""The documentation's sources cover the public API, the README's commands and the paper's
figures (the build itself, ``bash docs/build.sh``, checks that every page renders)."""

import ast
import importlib.util
import inspect
import io
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import roadprofile
import vehicle
from tests.conftest import PAPER_FIGURES

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
# an autodoc directive and the object it documents
DIRECTIVE = re.compile(r"^\.\. auto(?:function|class|exception|data|module)::\s+(\S+)", re.M)

# a URL, also scheme-relative (//host/...)
REMOTE = re.compile(r"^(?:[a-z][a-z0-9+.-]*:)?//", re.I)

pytestmark = pytest.mark.skipif(not DOCS.is_dir(), reason=f"{DOCS} is absent")


def documented() -> set[str]:
    pages = (DOCS / "api").glob("*.rst")
    return {name for page in pages for name in DIRECTIVE.findall(page.read_text("utf-8"))}


def conf() -> dict[str, object]:
    """The top-level assignments of docs/conf.py, read, not run (running it clears the build's
    generated files): literals as values, list items and other expressions as their source."""

    def value(node: ast.expr) -> object:
        if isinstance(node, ast.List):
            return [value(item) for item in node.elts]
        try:
            return ast.literal_eval(node)
        except ValueError:
            return ast.unparse(node)

    values = {}
    for node in ast.parse((DOCS / "conf.py").read_text("utf-8")).body:
        if isinstance(node, ast.Assign):
            targets, assigned = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, assigned = [node.target], node.value
        else:
            continue
        values.update({t.id: value(assigned) for t in targets if isinstance(t, ast.Name)})
    return values


def css_rules(text: str) -> list[tuple[list[str], str]]:
    """(selectors, declarations) of a flat CSS file (no @media blocks)."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return [
        ([s.strip() for s in selectors.split(",")], body)
        for selectors, body in re.findall(r"([^{}]+)\{([^{}]*)\}", text)
    ]


def first_code_block(text: str) -> list[str]:
    block = re.search(r"^```[^\n]*\n(.*?)^```", text, re.M | re.S)
    return [line.strip() for line in block.group(1).splitlines() if line.strip()]


@pytest.mark.parametrize("package", [roadprofile, vehicle], ids=lambda p: p.__name__)
def test_every_public_name_has_an_api_entry(package):
    missing = [
        f"{package.__name__}.{name}"
        for name in package.__all__
        if f"{package.__name__}.{name}" not in documented()
    ]
    assert not missing, f"public names without an autodoc entry in docs/api: {missing}"


def test_api_entries_name_objects_that_exist():
    unknown = []
    for name in sorted(documented()):
        module, _, attribute = name.rpartition(".")
        try:
            target = __import__(module, fromlist=["_"]) if module else None
            if target is not None and attribute and not hasattr(target, attribute):
                unknown.append(name)
        except ImportError:
            unknown.append(name)
    assert not unknown, f"docs/api documents names that do not exist: {unknown}"


def test_getting_started_shows_the_readme_commands():
    readme = (ROOT / "README.md").read_text("utf-8")
    page = (DOCS / "getting_started.rst").read_text("utf-8")
    commands = first_code_block(readme)
    assert len(commands) == 2
    for command in commands:
        assert command in page, f"README command {command!r} is not in getting_started.rst"


def test_paper_page_shows_every_figure_the_script_writes():
    page = (DOCS / "paper.rst").read_text("utf-8")
    script = (ROOT / "examples" / "reproduce_paper.py").read_text("utf-8")
    shown = re.findall(r"^\.\. scratch-figure::\s+(\S+)", page, re.M)
    for figure in PAPER_FIGURES:
        assert figure in script, f"examples/reproduce_paper.py no longer writes {figure}"
        assert figure in shown, f"docs/paper.rst does not show {figure}"


def test_formulas_render_without_a_network():
    # MathJax is published with the pages (from sphinx-mathjax-offline), not loaded from a CDN
    values = conf()
    assert "sphinx.ext.mathjax" in values["extensions"]
    path = values.get("mathjax_path")
    assert isinstance(path, str) and path, "conf.py sets no local mathjax_path (default: a CDN)"
    assert not REMOTE.match(path), f"mathjax_path {path!r} is a URL"
    source = (DOCS / "conf.py").read_text("utf-8")
    assert 'find_spec("sphinx-mathjax-offline")' in source
    assert "str(MATHJAX_STATIC)" in values["html_static_path"]


def test_the_bundled_mathjax_has_the_file_the_pages_load():
    spec = importlib.util.find_spec("sphinx-mathjax-offline")
    if spec is None or spec.origin is None:
        pytest.skip("sphinx-mathjax-offline (the docs extra) is not installed")
    path = conf().get("mathjax_path")
    assert isinstance(path, str), "conf.py sets no mathjax_path"
    assert (Path(spec.origin).parent / "static" / path).is_file()


def test_wide_outputs_and_tables_scroll_inside_their_block():
    values = conf()
    css = DOCS / "_static" / "roadprofile.css"
    assert "_static" in values["html_static_path"]
    assert css.name in values["html_css_files"]
    assert css.is_file()
    scrolling = [
        selector
        for selectors, body in css_rules(css.read_text("utf-8"))
        if re.search(r"(?:^|;)\s*overflow-x\s*:\s*auto\b", body)
        for selector in selectors
    ]
    for element in ("pre", "table"):
        assert any(re.search(rf"\b{element}\b", s) for s in scrolling), (
            f"{css.name} has no overflow-x: auto rule for {element}"
        )


@pytest.mark.skipif(shutil.which("grep") is None, reason="needs grep")
def test_the_build_rejects_pages_that_load_from_the_network():
    script = (DOCS / "build.sh").read_text("utf-8")
    assert re.search(r"^python -m sphinx -W ", script, re.M), "docs/build.sh without -W"
    pattern = re.search(r"^remote='([^']+)'$", script, re.M).group(1)
    pages = {
        '<script defer="defer" src="https://cdn.jsdelivr.net/npm/mathjax@4/tex-mml-chtml.js">': 1,
        '<script src="//cdn.example.org/x.js"></script>': 1,
        '<link rel="stylesheet" type="text/css" href="http://example.org/x.css" />': 1,
        '<script defer="defer" src="../_static/mathjax/tex-chtml.js"></script>': 0,
        '<link rel="stylesheet" type="text/css" href="_static/roadprofile.css?v=1" />': 0,
        '<link rel="canonical" href="https://example.org/docs/" />': 0,
        '<a href="https://doi.org/10.1000/1">paper</a>': 0,
    }
    for page, remote in pages.items():
        found = subprocess.run(["grep", "-Eiq", pattern], input=page, text=True, check=False)
        assert (found.returncode == 0) == bool(remote), page


def test_an_api_entry_does_not_change_the_defaults_a_later_command_reads(tmp_path):
    # The docs run their commands in the build's process (docs/_ext/runcode.py), after the
    # API pages' autodoc, in a sequential build. With autodoc_preserve_defaults autodoc set
    # __signature__ on the functions it documented, with the defaults' source text
    # ("0.2 * IN"), and `roadprofile smoothness`, which takes its default blanking band from
    # profile_index's signature, then failed. One page here: the API entry, then the command,
    # with docs/conf.py's extensions and autodoc settings.
    pytest.importorskip("sphinx")
    from sphinx.application import Sphinx

    values = conf()
    wanted = {"sphinx.ext.autodoc", "numpydoc", "runcode"}
    extensions = [name for name in values["extensions"] if name in wanted]
    assert {"sphinx.ext.autodoc", "runcode"} <= set(extensions)
    if "numpydoc" in extensions and importlib.util.find_spec("numpydoc") is None:
        extensions.remove("numpydoc")
    settings = {name: value for name, value in values.items() if name.startswith("autodoc_")}
    source, scratch = tmp_path / "source", tmp_path / "extra"
    source.mkdir()
    road = tmp_path / "road.csv"
    roadprofile.write(roadprofile.synthesize("B", length=60.0, dx=0.1, seed=1), road)
    lines = [
        "import sys",
        f"sys.path.insert(0, {str(DOCS / '_ext')!r})",
        f"extensions = {extensions!r}",
        f"runcode_root = {str(ROOT)!r}",
        f"runcode_extra_dir = {str(scratch)!r}",
        *(f"{name} = {value!r}" for name, value in settings.items()),
    ]
    (source / "conf.py").write_text("\n".join(lines) + "\n", "utf-8")
    (source / "index.rst").write_text(
        "Page\n====\n\n.. autofunction:: roadprofile.profile_index\n\n"
        f".. runcommand:: roadprofile smoothness {road} --segment 20 --json\n",
        "utf-8",
    )
    function = roadprofile.profile_index
    defaults = {
        name: parameter.default
        for name, parameter in inspect.signature(function).parameters.items()
        if parameter.default is not parameter.empty
    }
    warnings = io.StringIO()
    try:
        app = Sphinx(
            source,
            source,
            tmp_path / "out",
            tmp_path / "doctrees",
            "dummy",
            status=None,
            warning=warnings,
            freshenv=True,
        )
        app.build()
        after = inspect.signature(function).parameters
        assert isinstance(after["blanking_band"].default, float)
        assert {name: after[name].default for name in defaults} == defaults
        assert app.statuscode == 0 and not warnings.getvalue(), warnings.getvalue()
        text = app.env.get_doctree("index").astext()
        # the entry, and the command's JSON with the default blanking band
        assert "blanking_band=0.00508" in text and '"blanking_band_m": 0.00508' in text
    finally:
        vars(function).pop("__signature__", None)  # no other test sees a failure's leftovers
