"""Errors worded for the command line: the option a user typed, not the library's keyword.

A library error names its parameter in `roadprofile.ProfileError.parameter`; `error_text`
names the option of it (`roadprofile.app.cli.options.OPTION_NAMES`). A `UsageError` is the
command line's own, already worded with its options.

`option_wording` is the fallback for the errors that do not carry their parameter yet:
it rewrites the library's keywords in the message (``pass dx=`` -> ``use --dx``). It is
kept for the raise sites of library modules not converted to ``parameter=`` (see the
report of the command-line refactor) and for warnings, which have no parameter.
"""

from __future__ import annotations

import re

from roadprofile.app.cli.options import FLAGS, OPTION_NAMES, option_name
from roadprofile.profile import ProfileError

__all__ = ["UsageError", "error_text", "option_wording"]


class UsageError(ProfileError):
    """Bad use of the command line; the message names the options as typed."""


def error_text(exc: ProfileError) -> str:
    """The message of `exc` as the command line shows it, naming its option."""
    message = str(exc)
    if isinstance(exc, UsageError):
        return message
    parameter = getattr(exc, "parameter", None)
    option = option_name(parameter) if parameter is not None else None
    lead = f"{parameter}: "
    if option is not None and message.startswith(lead):
        return f"{option}: {message[len(lead):]}"
    return option_wording(message)


# -- the fallback: keywords in a message without its parameter -----------------------------------
_NAMES = "|".join(sorted(OPTION_NAMES, key=len, reverse=True))
# a keyword and its value as the library writes them: dx=0.25, gaps='interpolate',
# missing=(value,), threshold='160 in/mi', units= (no value)
_VALUE = r"""(?:'[^']*'|"[^"]*"|\([^)]*\)|[^\s,;)'"]+)?"""
_KEYWORD = re.compile(rf"(\bpass )?(?<![\w.-])({_NAMES})=({_VALUE})")
_LEADING_NAME = re.compile(rf"^({_NAMES}): ")
# a parameter named with an underscore (segment_length) is never a word of prose
_SNAKE = "|".join(sorted((n for n in OPTION_NAMES if "_" in n), key=len, reverse=True))
_SNAKE_NAME = re.compile(rf"(?<![\w.-])({_SNAKE})(?![\w=])")


def _option_value(value: str) -> str:
    """A Python literal as typed after an option: 'a' -> a, (v,) -> v, (2.5, 'm') -> '2.5 m'."""
    if value.startswith("(") and value.endswith(")"):
        parts = [part.strip().strip("'\"") for part in value[1:-1].split(",") if part.strip()]
        return parts[0] if len(parts) == 1 else "'" + " ".join(parts) + "'"
    if value[:1] in "'\"" and value[-1:] == value[:1]:
        inner = value[1:-1]
        return f"'{inner}'" if " " in inner else inner
    return value


def _keyword(match: re.Match) -> str:
    said, name, value = match.group(1), match.group(2), match.group(3)
    option = OPTION_NAMES[name]
    end = match.string[match.end() : match.end() + 2]
    if not said and end == " m" and "_" not in name:
        return match.group(0)  # "dx=0.25 m": a value told, not an option to give
    shown = option if option in FLAGS or not value else f"{option} {_option_value(value)}"
    return f"use {shown}" if said else shown


def option_wording(message: str) -> str:
    """A library message worded for the command line: ``pass dx=`` -> ``use --dx``."""
    message = _LEADING_NAME.sub(lambda m: f"{OPTION_NAMES[m.group(1)]}: ", message)
    message = _KEYWORD.sub(_keyword, message)
    return _SNAKE_NAME.sub(lambda m: OPTION_NAMES[m.group(1)], message)
