"""The CLI fuzz (issue 18): every option of every subcommand with hostile values.

Every option that takes a value is enumerated from the parser itself (`build_parser`), so an
option added later is fuzzed too, and tried with non-finite, huge, tiny, negative, zero,
empty and garbage values (lists, as ``--speeds``, with empty items too) on small inputs. A
run must end in exit 0, 2 or 3, never 1 (an internal error) nor a traceback, within 30 s; a
refusal is one line on stderr naming the option; a success writes something, with no
``nan``/``inf`` or absurd exponent where a number is expected. The counts are printed by
`test_fuzz_summary` (``pytest -s``).
"""

from __future__ import annotations

import argparse
import collections
import re
import time

import pytest

import roadprofile as rp
from roadprofile.app.cli import build_parser, main
from roadprofile.app.cli.options import REPORT_ONLY
from tests.conftest import deadline

#: The values every option is given; lists get `LIST_VALUES` as well.
VALUES = ("nan", "inf", "-inf", "1e300", "-1", "0", "", "garbage", "1e-300")
LIST_VALUES = ("10,,20", ",", "60,")
#: Options whose value is a list of comma-separated items.
LISTS = {"--speeds"}
#: The longest a run may take [s].
MAX_SECONDS = 30
#: A number a result never has: nan, inf, or an exponent of three digits (1e-313, 1e+148).
JUNK = re.compile(r"(?<![\w.-])-?(nan|inf|infinity)(?![\w])|\d[eE][-+]?\d{3,}", re.IGNORECASE)

#: Runs, refusals (exit 2), successes (exit 0) and partial results (exit 3), by command.
COUNTS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _valued_options(sub: argparse.ArgumentParser) -> list[argparse.Action]:
    return [
        action
        for action in sub._actions
        if action.option_strings and action.nargs != 0 and action.dest != "help"
    ]


CASES = [
    (command, action.option_strings[-1])
    for command, sub in _subparsers().items()
    for action in _valued_options(sub)
]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A small road of 120 m at 0.25 m (CSV), a second run of it, and a folder of the five."""
    folder = tmp_path_factory.mktemp("fuzz")
    road = rp.synthesize("B", length=120.0, dx=0.25, seed=3)
    paths = []
    for i in range(5):  # certify's five runs: one road, each a little different
        run = rp.synthesize("A", length=120.0, dx=0.25, seed=20 + i)
        path = folder / f"run{i}.csv"
        rp.write(rp.Profile(road.elevation + 0.1 * run.elevation, 0.25, name=f"run{i}"), path)
        paths.append(str(path))
    return folder, paths


def _base(command: str, folder, paths) -> list[str]:
    """A quick, valid run of `command` (options first, so a fuzzed one replaces its own)."""
    one = paths[0]
    return {
        "analyze": ["analyze", one],
        "report": ["report", one, "-o", "r.html", "--speeds", "60"],
        "synth": ["synth", "--class", "C", "--length", "50", "--dx", "0.5", "-o", "-"],
        "classify": ["classify", one],
        "iri": ["iri", one],
        "smoothness": ["smoothness", one],
        "certify": ["certify", *paths, "--min-overlap", "20"],
        "ride": ["ride", one, "--speeds", "60"],
        "survey": ["survey", one, "--workers", "1", "-o", "-"],
        "faulting": ["faulting", one, "--window", "1"],  # at 0.25 m: 4 samples per line
        "grind": ["grind", one, "--threshold", "3 m/km"],
        "view": ["view", one, "-o", "v.html"],
    }[command]


def _argv(base: list[str], action: argparse.Action, value: str) -> list[str]:
    """`base` with `action`'s option given `value` (in place of its own value, if it has
    one), as ``--option=value`` so that ``-1`` and ``-inf`` are values, not options."""
    option = action.option_strings[-1]
    argv = list(base)
    for i, word in enumerate(argv):
        if word in action.option_strings:
            del argv[i : i + 2]
            break
    else:
        if option == "--gd-n0":  # synth: --class or --gd-n0, one of the two
            i = argv.index("--class")
            del argv[i : i + 2]
    if action.nargs == 2:  # --band LOW HIGH: the value as the lower bound
        return [*argv, option, value, "2"]
    if action.dest in REPORT_ONLY and argv[0] == "analyze":  # these need --report
        argv += ["--report", "r.html", *(("--speeds", "60") if action.dest != "speeds" else ())]
    return [*argv, f"{option}={value}"]


class _TooLong(Exception):
    pass


@pytest.mark.parametrize(("command", "option"), CASES, ids=[f"{c} {o}" for c, o in CASES])
def test_every_option_refuses_or_survives_hostile_values(
    capsys, inputs, tmp_path, monkeypatch, command, option
):
    from matplotlib.figure import Figure

    monkeypatch.chdir(tmp_path)  # an output named 'garbage' is written here
    # the report's figures are drawn (every plot call runs) but not rasterised: a PNG takes
    # a second, and no option reaches the rasteriser
    monkeypatch.setattr(Figure, "savefig", lambda self, buffer, **kwargs: buffer.write(b"PNG"))
    folder, paths = inputs
    action = next(a for a in _valued_options(_subparsers()[command]) if option in a.option_strings)
    values = VALUES + (LIST_VALUES if option in LISTS else ())
    free_text = action.type is None and action.choices is None
    problems = []
    for value in values:
        argv = _argv(_base(command, folder, paths), action, value)
        started = time.monotonic()
        try:
            with deadline(MAX_SECONDS, _TooLong):
                code = main(argv)
        except SystemExit as exc:  # argparse's refusal
            code = exc.code
        except _TooLong:
            problems.append(f"{option} {value!r}: over {MAX_SECONDS} s")
            continue
        except Exception as exc:  # noqa: BLE001 - what escapes main is a finding
            code = f"{type(exc).__name__}: {exc}"
        out, err = capsys.readouterr()
        seconds = time.monotonic() - started
        COUNTS[command]["runs"] += 1
        COUNTS[command][{0: "successes", 2: "refusals", 3: "partial"}.get(code, "other")] += 1
        where = f"{option} {value!r} (exit {code}, {seconds:.1f} s)"
        if code not in (0, 2, 3):
            problems.append(f"{where}: {err.strip()[-300:]}")
        elif "Traceback" in err:
            problems.append(f"{where}: a traceback")
        elif code == 2:
            lines = err.strip().splitlines()
            if len(lines) != 1:
                problems.append(f"{where}: {len(lines)} lines: {err.strip()[-300:]}")
            elif not _names(lines[0], action.option_strings) and not _names_file(lines[0], value):
                problems.append(f"{where}: does not name {option}: {lines[0]}")
        elif code == 0:
            if not out.strip():
                problems.append(f"{where}: no output")
            elif not (free_text and value in ("nan", "inf", "-inf", "1e300", "1e-300")):
                junk = JUNK.search(out)
                if junk:
                    problems.append(f"{where}: {junk.group(0)!r} in the output")
    assert not problems, "\n".join(problems)


def _names(line: str, options: list[str]) -> bool:
    """Whether an error line names one of `options` (argparse says ``argument -o/--output``)."""
    return any(re.search(rf"(?<![\w-]){re.escape(o)}(?![\w-])", line) for o in options)


def _names_file(line: str, value: str) -> bool:
    """Whether an error line names the file an option was given (``garbage: no such file``),
    as every error about a file does."""
    return bool(value) and line.partition(": error: ")[2].startswith(f"{value}: ")


def test_fuzz_summary():
    """The counts of the fuzz above (printed with ``pytest -s``): every run is counted once,
    and none ended in another exit status."""
    total = collections.Counter()
    for command, counts in sorted(COUNTS.items()):
        total.update(counts)
        print(f"fuzz {command}: {dict(counts)}")
    print(f"fuzz total: {dict(total)}")
    if not total:
        pytest.skip("the fuzz cases were deselected in this run (-k or -m): nothing to count")
    outcomes = ("successes", "refusals", "partial")
    assert total["runs"] == sum(total[k] for k in outcomes)
    assert total["other"] == 0
