"""Every `ProfileError` whose message starts with a parameter's name carries it.

An application names its own option for a bad parameter from `ProfileError.parameter`
(the command line: ``segment_length`` -> ``--segment``), and rewords the other library
keywords a message names (``pass dx=``) from `ProfileError.mentions`, never by guessing
over the message. The scans below read the library's source: a ``raise ProfileError(
"name: ...")`` without ``parameter="name"``, or a message naming ``dx=`` without
``mentions=("dx",)``, fails here rather than in a user's terminal.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from roadprofile.app.cli.options import OPTION_NAMES
from roadprofile.app.cli.wording import UNCONVERTED, _reworded, option_wording

SRC = Path(__file__).resolve().parents[1] / "src"

# The modules others are changing now: their raise sites still go without parameter= (their
# errors are worded by the command line's regex, `roadprofile.app.cli.wording.UNCONVERTED`).
# Remove an entry once its module is converted.
NOT_YET = (
    "roadprofile/iso8608.py",
    "roadprofile/iso8608/",  # the package it is being split into
    "roadprofile/passes.py",
    "roadprofile/app/analysis",
    "roadprofile/app/report",
)
# Leading names that are not a parameter: a class, a method or a function speaking.
NOT_PARAMETERS = {
    ("roadprofile/spectrum.py", "Spectrum"),
    ("roadprofile/spectrum.py", "band_edges"),  # Spectrum.band_edges()
    ("roadprofile/spectrum.py", "octave"),  # Spectrum.octave(); also plot's octave=, below
    ("roadprofile/synthesis/harmonics.py", "synthesize"),
}
# Names in a message that are not the parameter of that name: vehicle.plot's frames carry
# attrs['speed_kmh'] (a DataFrame attribute, not the ``speed_kmh=`` of vehicle.plot.frequency).
NOT_MENTIONS = {("vehicle/plot.py", "speed_kmh")}
_LEAD = re.compile(r"^([A-Za-z_]\w*): ")
_HOLE = "\x00"  # stands for a {value} of an f-string


def _text(node: ast.expr) -> str | None:
    """The literal text of a message, each ``{...}`` of an f-string a `_HOLE`."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(v.value if isinstance(v, ast.Constant) else _HOLE for v in node.values)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return (_text(node.left) or _HOLE) + (_text(node.right) or _HOLE)
    return None


def _raise_sites():
    """(path relative to src, line, message text, keywords) of each ``ProfileError(...)``."""
    for path in sorted([*SRC.glob("roadprofile/**/*.py"), *SRC.glob("vehicle/**/*.py")]):
        rel = path.relative_to(SRC).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "ProfileError"
                and node.args
            ):
                text = _text(node.args[0])
                if text is not None:
                    yield rel, node.lineno, text, {k.arg: k.value for k in node.keywords}


SITES = list(_raise_sites())


def _converted(rel: str) -> bool:
    return not rel.startswith(NOT_YET)


def test_the_scan_finds_the_raise_sites():
    assert len(SITES) > 300
    assert any(rel == "roadprofile/spectrum.py" for rel, *_ in SITES)


def test_a_message_starting_with_a_parameter_carries_it():
    missing = []
    for rel, line, text, keywords in SITES:
        lead = _LEAD.match(text)
        if not lead or not _converted(rel) or (rel, lead.group(1)) in NOT_PARAMETERS:
            continue
        given = keywords.get("parameter")
        if not (isinstance(given, ast.Constant) and given.value == lead.group(1)):
            missing.append(f"{rel}:{line}: {lead.group(1)}")
    assert not missing, "raise sites without parameter=<their leading name>:\n" + "\n".join(
        missing
    )


def test_the_not_parameters_are_still_raised():
    # an entry of NOT_PARAMETERS that no message starts with any more is removed
    leads = {(rel, m.group(1)) for rel, _, text, _ in SITES if (m := _LEAD.match(text))}
    assert NOT_PARAMETERS <= leads


def test_a_message_naming_a_library_keyword_mentions_it():
    """``pass dx=``, ``dx=0.25``, ``segment_length`` after the lead: in ``mentions``."""
    missing = []
    for rel, line, text, keywords in SITES:
        if not _converted(rel):
            continue
        lead = _LEAD.match(text)
        body = text[lead.end() :] if lead else text
        named = {n for n in OPTION_NAMES if _words(body, n) and (rel, n) not in NOT_MENTIONS}
        mentions = keywords.get("mentions")
        if mentions is None:
            declared: set[str] = set()
        elif isinstance(mentions, ast.Tuple):
            declared = {e.value for e in mentions.elts if isinstance(e, ast.Constant)}
        else:  # computed (the parameters of a detrend method): trusted
            continue
        if named - declared:
            missing.append(f"{rel}:{line}: {sorted(named - declared)}")
    assert not missing, "messages naming keywords not in mentions=:\n" + "\n".join(missing)


def _words(body: str, name: str) -> bool:
    """Whether the command line rewords `name` in `body` (keyword=value, snake_name)."""
    return option_wording(body) != body and _reworded(body, (name,)) != body


def test_the_unconverted_modules_are_the_allowed_ones():
    modules = {m.removeprefix("roadprofile.").replace(".", "/") for m in UNCONVERTED}
    assert {f"roadprofile/{m}" for m in modules} <= {p.rstrip("/").removesuffix(".py")
                                                     for p in NOT_YET}
