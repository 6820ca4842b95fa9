"""How a profile was made: one record per processing step, by one mechanism.

`Step` is an entry of `Profile.history` (and `Spectrum.history`): its text is what the
history shows, and it also carries the public function that took the step, the function's
arguments and the library's version, as ObsPy's ``_add_processing_info`` records a trace's
processing. `records` is the decorator every public processing function wears.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterable, Mapping
from types import MappingProxyType
from typing import Any, TypeVar

import numpy as np

__all__ = ["Step", "records", "stamp"]

#: Longest argument value a step shows (longer ones are cut, as ObsPy cuts them)
ARGUMENT_CHARS = 60

F = TypeVar("F", bound=Callable[..., Any])


class Step(str):
    """One processing step: the text the history shows, with who took it and how.

    Parameters
    ----------
    text : str
        What was done, in words (the history entry as a user reads it).
    function : str, default ""
        The public function that took the step, e.g. ``"roadprofile.detrend"``; empty
        for a step recorded by hand or read back from a file.
    arguments : mapping of str to str, optional
        The function's arguments, each shown by its ``repr`` (cut to `ARGUMENT_CHARS`);
        profiles and arrays are shown by their name and size, not their samples.
    version : str, default ""
        ``roadprofile.__version__`` of the library that took the step.

    Notes
    -----
    A `Step` is a `str`: it compares, prints, joins and serialises to JSON as its text, so
    a history stays a tuple of str. `describe` gives ObsPy's form of the record.
    """

    def __new__(
        cls,
        text: str,
        function: str = "",
        arguments: Mapping[str, str] | None = None,
        version: str = "",
    ) -> Step:
        step = super().__new__(cls, text)
        step.__dict__.update(
            function=str(function),
            arguments=MappingProxyType(dict(arguments or {})),
            version=str(version),
        )
        return step

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"Step is read-only: cannot set {name!r}")

    def __reduce__(self):
        return (Step, (str(self), self.function, dict(self.arguments), self.version))

    def describe(self) -> str:
        """The record in ObsPy's form: ``roadprofile 0.1.0: detrend(method='linear')``."""
        shown = ", ".join(f"{name}={value}" for name, value in self.arguments.items())
        call = f"{self.function.removeprefix('roadprofile.')}({shown})"
        return f"roadprofile {self.version}: {call}" if self.function else str(self)


def shown(value: Any) -> str:
    """An argument as a step records it: data by kind and size, the rest by its repr."""
    from roadprofile.profile import Profile

    if isinstance(value, Profile):
        return f"<Profile {value.name!r}: {value.n} samples>"
    if isinstance(value, np.ndarray):
        return f"<array {value.dtype} {value.shape}>"
    if isinstance(value, list | tuple) and any(isinstance(v, Profile) for v in value):
        return f"<{len(value)} profiles>"
    text = repr(value)
    return text if len(text) <= ARGUMENT_CHARS else text[: ARGUMENT_CHARS - 3] + "..."


def _inherited(history: tuple[str, ...], inputs: Iterable[tuple[str, ...]]) -> int:
    """How many leading entries of `history` came with an input profile (the longest)."""
    longest = 0
    for before in inputs:
        if len(before) > longest and history[: len(before)] == before:
            longest = len(before)
    return longest


def stamp(result: Any, function: str, arguments: Mapping[str, str], inputs=()) -> Any:
    """`result` with each new plain-text step of its history made a `Step` of `function`.

    Parameters
    ----------
    result : Profile, Spectrum, tuple, list or dict of them
        What a processing function returned; other values are returned as they are.
    function : str
        The public name of the function, e.g. ``"roadprofile.detrend"``.
    arguments : mapping of str to str
        Its arguments, as `shown` shows them.
    inputs : iterable of tuple of str
        The histories of the profiles it took: entries that came with them are theirs,
        not this step's, and are left as they are.

    Returns
    -------
    The same kind of value. A `Profile` shares its samples with `result` (no copy).
    """
    from roadprofile import __version__
    from roadprofile.profile import Profile
    from roadprofile.spectrum import Spectrum

    inputs = tuple(inputs)

    def one(item):
        if isinstance(item, Profile | Spectrum):
            history = item.history
            first = _inherited(history, inputs)
            new = tuple(
                entry
                if i < first or isinstance(entry, Step)
                else Step(entry, function, arguments, __version__)
                for i, entry in enumerate(history)
            )
            return item.with_history(new) if _plain(new, history) else item
        return item

    if isinstance(result, tuple):
        return type(result)(one(item) for item in result) if _is_plain(result) else result
    if isinstance(result, list):
        return [one(item) for item in result]
    if isinstance(result, dict):
        return {key: one(item) for key, item in result.items()}
    return one(result)


def _plain(new: tuple[str, ...], old: tuple[str, ...]) -> bool:
    """True when `new` holds a `Step` where `old` held plain text (equal as strings)."""
    return any(type(a) is not type(b) for a, b in zip(new, old, strict=True))


def _is_plain(result: tuple) -> bool:
    """A plain tuple of results (not a named tuple or a dataclass-like record)."""
    return type(result) is tuple


def records(function: str | None = None) -> Callable[[F], F]:
    """Decorate a public processing function so that each step it takes is recorded.

    Parameters
    ----------
    function : str, optional
        The public name the step records; default ``"roadprofile." + the function's name``.

    Returns
    -------
    callable
        The decorator. The wrapped function behaves and returns exactly as before; each
        history entry its result gained becomes a `Step` naming the function, its
        arguments (as `shown` shows them, the profiles it took left out) and the version.

    References
    ----------
    ObsPy, ``obspy.core.util.decorator._add_processing_info`` (a trace's
    ``stats.processing``): the model of one record per processing call.
    """

    def decorate(func: F) -> F:
        from roadprofile.profile import Profile

        signature = inspect.signature(func)
        public = function or f"roadprofile.{func.__name__}"

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            result = func(*args, **kwargs)
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()  # the record says every setting, given or default
            arguments, inputs = {}, []
            for name, value in bound.arguments.items():
                kind = signature.parameters[name].kind
                values = value.values() if kind is inspect.Parameter.VAR_KEYWORD else [value]
                for item in values:
                    if isinstance(item, Profile):
                        inputs.append(item.history)
                    elif isinstance(item, list | tuple):
                        inputs.extend(p.history for p in item if isinstance(p, Profile))
                if kind is inspect.Parameter.VAR_KEYWORD:
                    arguments.update((key, shown(item)) for key, item in value.items())
                elif not isinstance(value, Profile):
                    arguments[name] = shown(value)
            return stamp(result, public, arguments, inputs)

        return wrapper  # type: ignore[return-value]

    return decorate
