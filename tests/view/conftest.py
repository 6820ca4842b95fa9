"""Fixtures of the viewer's tests: a headless Chromium driven by Playwright, pages that
fail on any network request or console error, and the roads the tests view.

Playwright's own browser download cannot run here: the tests launch Debian's ``chromium``
(``.ci/run`` installs it) and skip, saying why, where there is none.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

#: Where Debian's chromium package puts the browser.
CHROMIUM = "/usr/bin/chromium"


def chromium_path() -> str | None:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    return found or (CHROMIUM if Path(CHROMIUM).exists() else None)


@pytest.fixture(scope="session")
def browser():
    """A headless Chromium (skips without Playwright or a chromium on this machine)."""
    path = chromium_path()
    if path is None:
        pytest.skip("no chromium found (apt-get install chromium; .ci/run installs it)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install '.[test]')")
    with sync_playwright() as p:
        launched = p.chromium.launch(executable_path=path, args=["--no-sandbox"])
        yield launched
        launched.close()


class Page:
    """A page of the viewer: `open` loads a file; every request but the file's own and
    every console error or uncaught exception is recorded, and `check` fails on them."""

    def __init__(self, browser, width=1300, height=1000):
        self.context = browser.new_context(viewport={"width": width, "height": height})
        self.page = self.context.new_page()
        self.blocked: list[str] = []
        self.errors: list[str] = []
        self.dialogs: list[str] = []
        self.url = None
        self.context.route("**/*", self._route)
        self.page.on("console", self._console)
        self.page.on("pageerror", lambda exc: self.errors.append(f"pageerror: {exc}"))
        self.page.on("dialog", self._dialog)

    def _route(self, route):
        url = route.request.url
        if url.split("#")[0] == self.url or url.startswith("data:"):
            route.continue_()
        else:
            self.blocked.append(url)
            route.abort()

    def _console(self, message):
        if message.type in ("error", "warning"):
            self.errors.append(f"console {message.type}: {message.text}")

    def _dialog(self, dialog):
        self.dialogs.append(dialog.message)
        dialog.dismiss()

    def open(self, path: Path, fragment: str = ""):
        self.url = Path(path).resolve().as_uri()
        self.page.goto(self.url + (f"#{fragment}" if fragment else ""))
        self.page.wait_for_function("document.body.dataset.ready === '1'", timeout=30_000)
        return self.page

    def check(self):
        assert not self.blocked, f"network requests: {self.blocked}"
        assert not self.errors, f"console errors: {self.errors}"
        assert not self.dialogs, f"dialogs opened: {self.dialogs}"

    def close(self):
        self.context.close()


@pytest.fixture
def viewer(browser):
    """A `Page` factory; each page is checked for requests and console errors at the end."""
    pages = []

    def make(**kwargs) -> Page:
        page = Page(browser, **kwargs)
        pages.append(page)
        return page

    yield make
    for page in pages:
        try:
            page.check()
        finally:
            page.close()


#: The bump of `bump_road`: a haversine of this height [m] at this distance [m].
BUMP_AT_M = 412.5
BUMP_HEIGHT_M = 0.03


@pytest.fixture(scope="session")
def bump_road(tmp_path_factory):
    """A 1 km two-track road (class A, 0.25 m) with one haversine bump on both tracks at
    `BUMP_AT_M`, written as an ERD (LEFT, RIGHT)."""
    import roadprofile as rp

    left, right = rp.synthesize_tracks("A", length=1000.0, dx=0.25, seed=7)
    tracks = [
        rp.add_event(t, "haversine", at=BUMP_AT_M, height=BUMP_HEIGHT_M, length=2.0)
        for t in (left, right)
    ]
    path = tmp_path_factory.mktemp("bump") / "bump.erd"
    rp.write(tuple(tracks), path)
    return path


@pytest.fixture(scope="session")
def long_run(tmp_path_factory):
    """The viewer of a 100 km two-track run at 0.25 m (800,002 samples), made once."""
    import roadprofile as rp

    left, right = rp.synthesize_tracks("A", length=100_000.0, dx=0.25, seed=11)
    path = tmp_path_factory.mktemp("long") / "long.html"
    rp.view({"LEFT": left, "RIGHT": right}, path, title="100 km")
    return path, left.elevation.size + right.elevation.size


def pixel_columns(png: bytes, colour: tuple[int, int, int], tolerance: int = 60) -> np.ndarray:
    """The RGB image of a screenshot and the mask of the pixels near `colour`."""
    import io

    from PIL import Image

    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    return np.abs(image - np.asarray(colour)).sum(axis=2) <= tolerance
