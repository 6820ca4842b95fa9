"""The screenshots of the viewer's guide page (docs/guide/viewer.rst), taken in Chromium.

Run from the repository: ``python examples/viewer_screenshots.py`` (needs Playwright and
Debian's chromium, as the viewer's tests). Writes docs/_static/viewer/*.png.
"""

import os
import shutil
import tempfile
import warnings
from pathlib import Path

import roadprofile as rp
from roadprofile.app.cli import main

OUT = Path(__file__).resolve().parents[1] / "docs" / "_static" / "viewer"


def pages(folder: Path) -> dict[str, tuple[Path, str]]:
    """The pages, made in `folder` (the working folder) from files named as a user names
    them there: the screenshots show "survey.erd", not where the run made them."""
    survey = Path("survey.erd")
    shutil.copyfile(rp.datasets.two_track_path(), survey)
    profile = folder / "survey.html"
    main(["view", str(survey), "--missing", "-9999", "--gaps", "interpolate",
          "--title", "Bundled two-track survey", "-o", str(profile)])
    roads = Path("roads")
    roads.mkdir()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for i, (road_class, length) in enumerate((("A", 2000), ("B", 1500), ("C", 1200))):
            left = rp.synthesize(road_class, length=length, dx=0.25, seed=i)
            right = rp.synthesize(road_class, length=length, dx=0.25, seed=i + 10)
            rp.write((left.derive(name="LEFT", step="left"),
                      right.derive(name="RIGHT", step="right")), roads / f"road{i}.erd")
    table = Path("segments.csv")
    main(["survey", str(roads), "--workers", "1", "-o", str(table)])
    network = folder / "network.html"
    main(["view", str(table), "-o", str(network)])
    return {
        "profile": (profile, ""),
        "zoom": (profile, "range=280,330"),
        "network": (network, ""),
    }


def main_screenshots() -> None:
    from playwright.sync_api import sync_playwright

    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=shutil.which("chromium") or "/usr/bin/chromium",
            args=["--no-sandbox"],
        )
        page = browser.new_page(viewport={"width": 1100, "height": 900})
        os.chdir(tmp)
        for name, (path, fragment) in pages(Path(tmp)).items():
            page.goto(path.resolve().as_uri() + (f"#{fragment}" if fragment else ""))
            page.wait_for_function("document.body.dataset.ready === '1'")
            if name == "zoom":
                box = page.locator(".panel[data-panel=elevation] .u-over").bounding_box()
                page.mouse.move(box["x"] + box["width"] * 0.45, box["y"] + 60)
            page.screenshot(path=str(OUT / f"{name}.png"), full_page=name != "profile")
            print(OUT / f"{name}.png")
        browser.close()


if __name__ == "__main__":
    main_screenshots()
