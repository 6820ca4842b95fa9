"""How a profile was made: one record per processing step, by one mechanism.

`Step` is an entry of `Profile.history` (and `Spectrum.history`): its text is what the
history shows, and it also carries the public function that took the step, the function's
arguments and the library's version, as ObsPy's ``_add_processing_info`` records a trace's
processing. `records` is the decorator every public processing function wears (functions
and methods alike: ``Profile.segment`` records ``"roadprofile.Profile.segment"``).

Who a step belongs to:

- a step a profile came with (the history of a profile, or spectrum, the function took,
  ``self`` included) keeps its own record;
- a step a public function called inside another one recorded keeps that record (the
  innermost public function that took it names it: `read_passes` leaves each profile's
  steps to the `read` of its file);
- a step read back from a file (a CSV ``# history:`` line, an ERD ``HISTORY`` line, an
  OpenCRG comment) is an earlier step, taken by whatever made the file: `read` makes it a
  `Step` with an empty ``function`` (and no arguments or version), its text as the file
  has it, and records only the steps it takes itself (``read csv file ...``, the units
  assumed, the gaps filled, ...);
- every other new entry is a step of the decorated function.

Recording costs a few microseconds a call, whatever the size of the profile: the
signature is read once, when the function is decorated; a profile is given its new history
without its samples being copied or checked again (`Profile.with_history`).
"""

from __future__ import annotations

import functools
import inspect
import sys
from collections.abc import Callable, Iterable, Mapping
from types import MappingProxyType
from typing import Any, TypeVar

import numpy as np

__all__ = ["Step", "earlier", "records", "stamp"]

#: Longest argument value a step shows (longer ones are cut in the middle; ObsPy cuts
#: them too)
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
        The function's arguments, each shown by its ``repr`` (cut to `ARGUMENT_CHARS`,
        in the middle);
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

    @classmethod
    def _made(cls, text: str, function: str, arguments: MappingProxyType, version: str) -> Step:
        """A step of `function` whose read-only `arguments` the steps of one call share."""
        step = str.__new__(cls, text)
        record = step.__dict__
        record["function"], record["arguments"], record["version"] = function, arguments, version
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


_NO_ARGUMENTS: MappingProxyType = MappingProxyType({})


def earlier(history: Iterable[str]) -> tuple[Step, ...]:
    """Steps read back from a file, taken before by whatever wrote it: `Step` s with an
    empty ``function`` (no arguments, no version), the text as the file has it, so that the
    function that reads them (`roadprofile.read`) does not claim them.
    """
    return tuple(
        step if isinstance(step, Step) else Step._made(str(step), "", _NO_ARGUMENTS, "")
        for step in history
    )


def _data_types() -> tuple[type, ...]:
    """(Profile, Spectrum), the values that carry a history; (Profile,) until
    `roadprofile.spectrum` is imported (by whom needs it: a `read` does not import it, a
    fresh process would pay milliseconds for it). This module is imported by theirs, and
    decorates `Profile`'s own methods: the classes are looked up on first use."""
    global _DATA, _VERSION
    if _DATA is None:
        from roadprofile import __version__
        from roadprofile.profile import Profile

        _DATA, _VERSION = (Profile,), __version__
    if len(_DATA) == 1:
        spectrum = getattr(sys.modules.get("roadprofile.spectrum"), "Spectrum", None)
        if spectrum is not None:
            _DATA = (_DATA[0], spectrum)
    return _DATA


_DATA: tuple[type, ...] | None = None
_VERSION = ""


_PLAIN = frozenset({int, float, str, bool, type(None)})


def shown(value: Any) -> str:
    """An argument as a step records it: data by kind and size, the rest by its repr."""
    if type(value) in _PLAIN:  # most settings: shown by their repr, at once
        return _cut(repr(value))
    data = _data_types()
    profile = data[0]
    if isinstance(value, profile):
        return f"<Profile {value.name!r}: {value.n} samples>"
    if isinstance(value, data[1:]):
        return f"<Spectrum {value.name!r}: {value.n.size} points>"
    if isinstance(value, np.ndarray):
        return f"<array {value.dtype} {value.shape}>"
    if isinstance(value, list | tuple) and any(isinstance(v, profile) for v in value):
        return f"<{len(value)} profiles>"
    return _cut(repr(value))


def _cut(text: str) -> str:
    """`text`, if longer than `ARGUMENT_CHARS`, cut in the middle: its start and its end
    kept (a path keeps its file name)."""
    if len(text) <= ARGUMENT_CHARS:
        return text
    head = (ARGUMENT_CHARS - 3) // 2
    return f"{text[:head]}...{text[len(text) - (ARGUMENT_CHARS - 3 - head):]}"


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
    frozen = MappingProxyType(dict(arguments))
    return _stamp(result, function, lambda: frozen, tuple(inputs))


def _stamp(result: Any, function: str, arguments: Callable[[], MappingProxyType], inputs):
    """`stamp`, the arguments made (by `arguments()`) only if a step needs them, once."""
    data = _data_types()
    made: list[MappingProxyType] = []

    def one(item):
        if not isinstance(item, data):
            return item
        history = item.history
        new = None
        for i in range(_inherited(history, inputs), len(history)):
            if not isinstance(history[i], Step):
                if new is None:  # the first new step: the record is made, once
                    new = list(history)
                    if not made:
                        made.append(arguments())
                new[i] = Step._made(history[i], function, made[0], _VERSION)
        return item if new is None else item.with_history(new)

    if isinstance(result, data):
        return one(result)
    if type(result) is tuple:  # a plain tuple of results (not a named tuple or record)
        return tuple(one(item) for item in result)
    if isinstance(result, list):
        return [one(item) for item in result]
    if isinstance(result, dict):
        return {key: one(item) for key, item in result.items()}
    return result


_POSITIONAL = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)


class _Binding:
    """A function's signature read once: the arguments of a call, given or default, in its
    order (what ``signature.bind(...).apply_defaults()`` gives, at a fraction of its cost).

    Only calls the function took are bound (the wrapper calls the function first), so the
    arguments fit the signature and are not checked again.
    """

    __slots__ = ("parameters", "names")

    def __init__(self, signature: inspect.Signature) -> None:
        self.parameters = tuple(
            (p.name, p.kind, p.default) for p in signature.parameters.values()
        )
        self.names = frozenset(
            p.name for p in signature.parameters.values()
            if p.kind is not inspect.Parameter.POSITIONAL_ONLY
        )

    def values(self, args: tuple, kwargs: dict) -> list[tuple[str, Any]]:
        """(name, value) of each parameter; a ``**kwargs`` parameter's items one by one."""
        bound = []
        given = len(args)
        used = 0
        for name, kind, default in self.parameters:
            if kind in _POSITIONAL:
                if used < given:
                    value = args[used]
                    used += 1
                elif kind is inspect.Parameter.POSITIONAL_OR_KEYWORD and name in kwargs:
                    value = kwargs[name]
                else:
                    value = default
            elif kind is inspect.Parameter.VAR_POSITIONAL:
                value, used = args[used:], given
            elif kind is inspect.Parameter.KEYWORD_ONLY:
                value = kwargs.get(name, default)
            else:  # VAR_KEYWORD
                bound.extend((key, item) for key, item in kwargs.items() if key not in self.names)
                continue
            bound.append((name, value))
        return bound


def records(function: str | None = None) -> Callable[[F], F]:
    """Decorate a public processing function so that each step it takes is recorded.

    Parameters
    ----------
    function : str, optional
        The public name the step records; default ``"roadprofile."`` + the function's
        qualified name (``"roadprofile.detrend"``, ``"roadprofile.Profile.segment"``).

    Returns
    -------
    callable
        The decorator. The wrapped function behaves and returns exactly as before; each
        history entry its result gained becomes a `Step` naming the function, its
        arguments (as `shown` shows them, every setting, given or default; the profiles
        and spectra it took, ``self`` included, left out: their histories are inherited,
        not this step's) and the version.

    Notes
    -----
    The signature is read when the function is decorated, and the arguments are shown
    only for a result that gained a step: a call costs a few microseconds more, whatever
    the size of its profiles, whose samples are neither copied nor checked again.

    References
    ----------
    ObsPy, ``obspy.core.util.decorator._add_processing_info`` (a trace's
    ``stats.processing``): the model of one record per processing call.
    """

    def decorate(func: F) -> F:
        binding = _Binding(inspect.signature(func))
        public = function or f"roadprofile.{func.__qualname__}"

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            result = func(*args, **kwargs)
            data = _data_types()
            profile = data[0]
            bound = binding.values(args, kwargs)
            inputs = []
            for _, value in bound:
                if isinstance(value, data):
                    inputs.append(value.history)
                elif isinstance(value, list | tuple):
                    inputs.extend(p.history for p in value if isinstance(p, profile))

            def arguments() -> MappingProxyType:
                return MappingProxyType(
                    {name: shown(value) for name, value in bound if not isinstance(value, data)}
                )

            return _stamp(result, public, arguments, inputs)

        return wrapper  # type: ignore[return-value]

    return decorate
