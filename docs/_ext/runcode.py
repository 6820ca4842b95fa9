"""Sphinx directives that run code while the docs build and show what it really printed.

``.. runpython::`` runs Python (one namespace and one scratch directory per page) and shows
the code, its output and its figures; ``.. runcommand::`` runs ``roadprofile ARGS`` or
``python SCRIPT``; ``.. scratch-figure::`` shows a figure that a command wrote.
"""

from __future__ import annotations

import contextlib
import io
import os
import random
import shlex
import shutil
import subprocess
import sys
import textwrap
import time
import traceback
import warnings
from pathlib import Path

import numpy as np
from docutils import nodes
from docutils.parsers.rst import directives
from docutils.parsers.rst.directives.images import Figure
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

# seconds of running code per page above which the build says so (the docs build is
# meant to take about a minute in all)
SLOW_PAGE_S = 15.0
# a script run by runcommand that takes longer than this fails the build
SCRIPT_TIMEOUT_S = 120.0
_STATE = "runcode"
# process-wide state a page's code could change, as it was before the first page (the
# extension is set up after conf.py has run): every page starts from it, so no page's output
# depends on which pages were read before it in the same process (a sequential build reads
# them all in one; -j N splits them among N)
_NUMPY_PRINT_OPTIONS = np.get_printoptions()
_NUMPY_ERRORS = np.geterr()
_NUMPY_RANDOM = np.random.get_state()  # noqa: NPY002 (the legacy global state is the point)
_RANDOM = random.getstate()
_MATPLOTLIB_RC: dict = {}


def _page_state(directive) -> dict:
    """Namespace, scratch directory and figure counter of the page being read."""
    env = directive.state.document.settings.env
    state = env.temp_data.get(_STATE)
    if state is None:
        docname = env.docname
        scratch = Path(env.doctreedir) / "runcode" / docname
        shutil.rmtree(scratch, ignore_errors=True)
        scratch.mkdir(parents=True)
        state = {"namespace": {"__name__": "__main__"}, "scratch": scratch, "figures": 0}
        _reset_global_options()
        state["seconds"] = 0.0
        env.temp_data[_STATE] = state
    return state


def _reset_global_options() -> None:
    """Undo what an earlier page's code set process-wide: numpy's print options, error
    handling and global random state, Python's random state, matplotlib's settings and
    open figures."""
    np.set_printoptions(**_NUMPY_PRINT_OPTIONS)
    np.seterr(**_NUMPY_ERRORS)
    np.random.set_state(_NUMPY_RANDOM)  # noqa: NPY002
    random.setstate(_RANDOM)
    if "matplotlib" in sys.modules:
        import matplotlib

        if _MATPLOTLIB_RC:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # deprecated settings are warned of
                matplotlib.rcParams.update(_MATPLOTLIB_RC)
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close("all")


def _snapshot_matplotlib(app) -> None:
    """matplotlib's settings once conf.py has run (MPLBACKEND=Agg), for _reset_global_options."""
    import matplotlib

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _MATPLOTLIB_RC.update(
            (key, value) for key, value in matplotlib.rcParams.items() if key != "backend"
        )


@contextlib.contextmanager
def _in_directory(path: Path):
    before = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(before)


def _literal(text: str, language: str) -> nodes.literal_block:
    block = nodes.literal_block(text, text)
    block["language"] = language
    return block


class RunPython(SphinxDirective):
    """Run the content as Python and show it with its output.

    Options: ``hide-code`` (show only the output), ``raises`` (the code must raise: show
    the exception's type and message as Python prints its last line), ``figure`` (save and
    show the matplotlib figures the code left open), ``width`` and ``alt`` (of the figures).
    """

    has_content = True
    option_spec = {
        "hide-code": directives.flag,
        "raises": directives.unchanged,
        "figure": directives.flag,
        "width": directives.unchanged,
        "alt": directives.unchanged,
    }

    def run(self) -> list[nodes.Node]:
        state = _page_state(self)
        code = "\n".join(self.content)
        result: list[nodes.Node] = []
        if "hide-code" not in self.options:
            result.append(_literal(code, "python"))
        output, problem = self._execute(code, state)
        if problem:
            return [self.state.document.reporter.error(problem, line=self.lineno)]
        if output.strip():
            result.append(_literal(output.rstrip("\n"), "none"))
        if "figure" in self.options:
            result.extend(self._figures(state))
        elif "matplotlib.pyplot" in sys.modules:  # figures not asked for are not kept
            sys.modules["matplotlib.pyplot"].close("all")
        return result

    def _execute(self, code: str, state: dict) -> tuple[str, str | None]:
        expected = self.options.get("raises")
        stream = io.StringIO()
        began = time.perf_counter()
        with (
            _in_directory(state["scratch"]),
            contextlib.redirect_stdout(stream),
            warnings.catch_warnings(record=True) as caught,
        ):
            warnings.simplefilter("always")
            try:
                exec(
                    compile(code, f"<{self.env.docname}:{self.lineno}>", "exec"),
                    state["namespace"],
                )
            except Exception as exc:  # shown when expected, else the build fails
                name = f"{type(exc).__module__}.{type(exc).__qualname__}"
                if expected is None or not (
                    type(exc).__qualname__ == expected or name == expected
                ):
                    detail = "".join(traceback.format_exception(exc))
                    return "", f"runpython: the code raised\n{detail}"
                print(f"{name}: {exc}")
            else:
                if expected is not None:
                    return "", f"runpython: expected {expected}, nothing was raised"
        state["seconds"] += time.perf_counter() - began
        for item in caught:
            print(f"{item.category.__name__}: {item.message}", file=stream)
        return stream.getvalue(), None

    def _figures(self, state: dict) -> list[nodes.Node]:
        import matplotlib.pyplot as plt

        images = []
        for number in plt.get_fignums():
            figure = plt.figure(number)
            state["figures"] += 1
            name = f"{Path(self.env.docname).name}-{state['figures']}.png"
            path = state["scratch"] / name
            figure.savefig(path, dpi=110, bbox_inches="tight")
            plt.close(figure)
            image = nodes.image(
                uri=_uri(self, path), alt=self.options.get("alt", "figure drawn by the code above")
            )
            image["width"] = self.options.get("width", "100%")
            images.append(image)
        if not images:
            return [self.state.document.reporter.error("runpython: no figure to show")]
        return images


class RunCommand(SphinxDirective):
    """Run a command and show it with its output: ``roadprofile ARGS`` in-process, or
    ``python SCRIPT ARGS`` (SCRIPT relative to the repository) in a new interpreter.

    Both run in the page's scratch directory. Options: ``returncode`` (expected, default
    0), ``keep`` (files the command writes, copied to the HTML output's root).
    """

    required_arguments = 1
    final_argument_whitespace = True
    option_spec = {"returncode": directives.nonnegative_int, "keep": directives.unchanged}

    def run(self) -> list[nodes.Node]:
        state = _page_state(self)
        words = shlex.split(self.arguments[0])
        runners = {"roadprofile": self._in_process, "python": self._script}
        if not words or words[0] not in runners:
            return [self._problem("expected 'roadprofile ...' or 'python SCRIPT ...'")]
        began = time.perf_counter()
        with _in_directory(state["scratch"]):
            code, out, err = runners[words[0]](words[1:])
        state["seconds"] += time.perf_counter() - began
        expected = self.options.get("returncode", 0)
        if code != expected:
            detail = textwrap.indent(err, "    ")
            return [self._problem(f"exited {code}, expected {expected}\n{detail}")]
        for name in self.options.get("keep", "").split():
            kept = state["scratch"] / name
            if not kept.is_file():
                return [self._problem(f"wrote no file {name!r} to keep")]
            target = Path(self.config.runcode_extra_dir)
            target.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(kept, target / kept.name)
        shown = f"$ {self.arguments[0]}\n{out}{err}".rstrip("\n")
        return [_literal(shown, "console")]

    def _problem(self, message: str) -> nodes.Node:
        return self.state.document.reporter.error(f"runcommand {self.arguments[0]!r}: {message}")

    @staticmethod
    def _in_process(argv: list[str]) -> tuple[int, str, str]:
        from roadprofile.app.cli import main

        out, err = io.StringIO(), io.StringIO()
        with (
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
            warnings.catch_warnings(),
        ):
            warnings.simplefilter("ignore")
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse's own errors and --help
                code = exc.code if isinstance(exc.code, int) else 1
        return code, out.getvalue(), err.getvalue()

    def _script(self, argv: list[str]) -> tuple[int, str, str]:
        if not argv:
            return 1, "", "no script named"
        root = Path(self.config.runcode_root)
        script = root / argv[0]
        # the checkout's packages first, as the docs document them
        path = os.pathsep.join([str(root / "src"), os.environ.get("PYTHONPATH", "")])
        done = subprocess.run(
            [sys.executable, str(script), *argv[1:]],
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONPATH": path, "MPLBACKEND": "Agg"},
            timeout=SCRIPT_TIMEOUT_S,
            check=False,
        )
        return done.returncode, done.stdout, done.stderr


class ScratchFigure(Figure):
    """``.. figure::`` of a file that code on this page wrote into the page's scratch
    directory (by name); the content is the caption, as for ``figure``."""

    def run(self) -> list[nodes.Node]:
        scratch = _page_state(self)["scratch"]
        path = scratch / self.arguments[0]
        if not path.is_file():
            message = f"scratch-figure: no file {self.arguments[0]!r} written on this page"
            return [self.state.document.reporter.error(message, line=self.lineno)]
        self.arguments[0] = _uri(self, path)
        return super().run()


def _uri(directive, path: Path) -> str:
    """The path of a file as an image URI relative to the page's source file."""
    env = directive.state.document.settings.env
    source_dir = Path(env.srcdir) / Path(env.docname).parent
    return Path(os.path.relpath(path, source_dir)).as_posix()


def _report_slow_page(app, doctree) -> None:
    state = app.env.temp_data.get(_STATE)
    if state and state["seconds"] > SLOW_PAGE_S:
        logger.info(f"runcode: {app.env.docname} ran code for {state['seconds']:.1f} s")


def setup(app):
    app.add_directive("runpython", RunPython)
    app.add_directive("runcommand", RunCommand)
    app.add_directive("scratch-figure", ScratchFigure)
    app.add_config_value("runcode_root", "", "env")
    app.add_config_value("runcode_extra_dir", "", "env")
    app.connect("builder-inited", _snapshot_matplotlib)
    app.connect("doctree-read", _report_slow_page)
    # a page's output depends on the library, not only on its own source: always re-read
    app.connect("env-get-outdated", lambda app, env, added, changed, removed: list(env.found_docs))
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
