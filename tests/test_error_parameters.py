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

# Modules whose errors carry their parameter but one of whose warnings still names a
# library keyword (passes: "within max_shift=±2 m"), reworded by the command line's
# regex (`roadprofile.app.cli.wording.UNCONVERTED`). Remove an entry once it is converted.
WARNINGS_NOT_YET = ("roadprofile/passes.py",)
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


def _text(node: ast.expr, local: dict[str, str]) -> str | None:
    """The literal text of a message, each ``{...}`` of an f-string a `_HOLE`, but for a
    ``{hint}`` of a string the function assigned before (its text, in place)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(_part(v, local) for v in node.values)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return (_text(node.left, local) or _HOLE) + (_text(node.right, local) or _HOLE)
    return None


def _part(value: ast.expr, local: dict[str, str]) -> str:
    if isinstance(value, ast.Constant):
        return value.value
    inner = value.value if isinstance(value, ast.FormattedValue) else None
    if isinstance(inner, ast.Name) and value.conversion == -1 and inner.id in local:
        return local[inner.id]
    return _HOLE


def _strings(function: ast.AST) -> dict[str, str]:
    """The strings a function assigns to a plain name (``hint = "..."``)."""
    local: dict[str, str] = {}
    for node in ast.walk(function):
        if (
            isinstance(node, ast.Assign)
            and len(node.targets) == 1
            and isinstance(node.targets[0], ast.Name)
        ):
            text = _text(node.value, {})
            if text is not None:
                local[node.targets[0].id] = text
    return local


def _raise_sites():
    """(path relative to src, line, message text, keywords) of each ``ProfileError(...)``."""
    for path in sorted([*SRC.glob("roadprofile/**/*.py"), *SRC.glob("vehicle/**/*.py")]):
        rel = path.relative_to(SRC).as_posix()
        tree = ast.parse(path.read_text(encoding="utf-8"))
        functions = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
        scope = {}  # call -> the strings of its innermost function
        for function in functions:  # outer first (ast.walk is breadth-first)
            local = _strings(function)
            for node in ast.walk(function):
                scope[node] = local
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "ProfileError"
                and node.args
            ):
                text = _text(node.args[0], scope.get(node, {}))
                if text is not None:
                    yield rel, node.lineno, text, {k.arg: k.value for k in node.keywords}


SITES = list(_raise_sites())


def _converted(rel: str) -> bool:
    return True  # every module's errors carry parameter= and mentions=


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


# A message starting with the value of one of these variables starts with a parameter's name
# (``f"{name}: expected ..."`` in a check given the name); sections.py's `name` is a label
# of an item (``sections[2]``), a pass's not a parameter.
NAME_VARIABLES = {"name", "what", "option", "parameter"}
NAME_LABELS = {"roadprofile/synthesis/sections.py"}


def test_a_message_starting_with_a_named_parameter_carries_it():
    missing = []
    for path in sorted([*SRC.glob("roadprofile/**/*.py"), *SRC.glob("vehicle/**/*.py")]):
        rel = path.relative_to(SRC).as_posix()
        if not _converted(rel) or rel in NAME_LABELS:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "ProfileError"
                and node.args
                and isinstance(node.args[0], ast.JoinedStr)
            ):
                continue
            first, *rest = node.args[0].values
            lead = getattr(first, "value", None)
            if not (
                isinstance(lead, ast.Name)
                and lead.id in NAME_VARIABLES
                and rest
                and str(getattr(rest[0], "value", "")).startswith(": ")
            ):
                continue
            given = {k.arg: k.value for k in node.keywords}.get("parameter")
            if not (isinstance(given, ast.Name) and given.id == lead.id):
                missing.append(f"{rel}:{node.lineno}: {{{lead.id}}}")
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
    allowed = {p.rstrip("/").removesuffix(".py") for p in WARNINGS_NOT_YET}
    assert {f"roadprofile/{m}" for m in modules} <= allowed


def test_the_warnings_of_converted_modules_name_no_keyword():
    """The command line shows them as they are (`wording.warning_text`): a warning that
    names ``dx=`` or ``segment_length`` would read as the library's, not as an option."""
    named = []
    for path in sorted([*SRC.glob("roadprofile/**/*.py"), *SRC.glob("vehicle/**/*.py")]):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith(WARNINGS_NOT_YET):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr == "warn"
                and node.args
            ):
                text = _text(node.args[0], {})
                if text is not None and option_wording(text) != text:
                    named.append(f"{rel}:{node.lineno}")
    assert not named, "warnings naming library keywords:\n" + "\n".join(named)
