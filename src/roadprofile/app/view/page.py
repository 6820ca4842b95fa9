"""The viewer's page: the page data (`roadprofile.app.view.content`, `.network`) and the
package's scripts and styles, inlined into one HTML file by the Jinja2 template
``roadprofile/app/templates/view.html.j2`` (through the report's environment: autoescaped,
strict, its compiled templates cached).
"""

from __future__ import annotations

import functools
from importlib import resources

from markupsafe import Markup

__all__ = ["SCRIPTS", "STYLES", "TEMPLATE", "asset", "render", "uplot_version"]

TEMPLATE = "view.html.j2"
#: The files inlined, in order, under ``roadprofile/app/view`` (the vendored uPlot first).
SCRIPTS = {
    "profile": ("vendor/uplot/uPlot.iife.min.js", "static/view.js"),
    "network": ("static/network.js",),
}
STYLES = ("vendor/uplot/uPlot.min.css", "static/view.css")
# what would end the element a file is inlined in
_CLOSERS = {".js": "</script", ".css": "</style"}


@functools.cache
def asset(name: str) -> str:
    """The text of a file of the view package (``static/view.js``), checked to be safe to
    inline: it cannot close the element it sits in."""
    text = resources.files("roadprofile.app.view").joinpath(name).read_text(encoding="utf-8")
    closer = _CLOSERS[name[name.rfind(".") :]]
    if closer in text.lower():
        raise RuntimeError(f"{name}: contains {closer!r}; it cannot be inlined")
    return text


def uplot_version() -> str:
    """The version of the vendored uPlot (``vendor/uplot/VERSION``)."""
    return (
        resources.files("roadprofile.app.view")
        .joinpath("vendor/uplot/VERSION")
        .read_text(encoding="utf-8")
        .strip()
    )


def render(data: dict, *, subtitle: str = "") -> str:
    """The page of `data` (its ``kind``: ``"profile"`` or ``"network"``), as one string."""
    from roadprofile import __version__
    from roadprofile.app.report import environment

    template = environment().get_template(TEMPLATE)
    return template.render(
        title=data["title"],
        subtitle=subtitle,
        version=__version__,
        uplot_version=uplot_version(),
        bands_source=data.get("bands_source", ""),
        data=data,
        styles=Markup("\n".join(asset(name) for name in STYLES)),
        scripts=[Markup(asset(name)) for name in SCRIPTS[data["kind"]]],
    )
