"""Labels of passes and the survey fields of a report's header."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import PurePath

from roadprofile.profile import Profile, ProfileError

__all__ = ["AVERAGE", "SURVEY_FIELDS", "labelled", "pass_labels", "printable", "survey_fields"]

#: Label of the averaged passes (no pass is ever labelled so: see `pass_labels`).
AVERAGE = "average"
#: The fields a road agency puts at the head of a report, in order.
SURVEY_FIELDS = ("section", "lane", "direction", "operator", "date", "device")
# header keys (lower case) that mean a survey field, beside the field's own name
_SURVEY_SYNONYMS = {
    "section": ("section id", "section_id", "sectionid", "section name", "route", "segment"),
    "lane": ("lane id", "lane_id", "lane number"),
    "direction": ("dir", "travel direction", "bound"),
    "operator": ("driver", "surveyor", "user", "technician"),
    "date": ("survey date", "test date", "date collected", "collected"),
    "device": ("profiler", "instrument", "equipment", "vehicle", "device id", "serial"),
}


def pass_labels(names: Sequence[str]) -> tuple[str, ...]:
    """A distinct, readable label per pass, from its file path or name.

    The label is the file stem, with as many parent folders as it takes to tell passes
    apart (``run1/left.csv``, ``run2/left.csv`` -> ``run1/left``, ``run2/left``); a pass
    whose stem is `AVERAGE` keeps its folder (or becomes ``"average (pass)"``), so it never
    collides with the average; what no folder tells apart gets `` (2)``, `` (3)``.

    Parameters
    ----------
    names : sequence of str
        Paths or names, one per pass; an empty one becomes ``"pass i"`` (1-based).
    """
    parts = []
    for i, name in enumerate(names):
        name = printable(name)
        path = PurePath(name) if name else PurePath(f"pass {i + 1}")
        pieces = [p for p in path.parts if p not in ("/", "\\", ".")] or [f"pass {i + 1}"]
        pieces[-1] = PurePath(pieces[-1]).stem or pieces[-1]
        parts.append(pieces)
    depth = [1] * len(parts)

    def label(i: int) -> str:
        return "/".join(parts[i][-depth[i] :])

    while True:
        labels = [label(i) for i in range(len(parts))]
        clash = {
            i
            for i, text in enumerate(labels)
            if (labels.count(text) > 1 or text == AVERAGE) and depth[i] < len(parts[i])
        }
        if not clash:
            break
        for i in clash:
            depth[i] += 1
    result: list[str] = []
    for text in labels:
        base = f"{AVERAGE} (pass)" if text == AVERAGE else text
        candidate, k = base, 2
        while candidate in result:
            candidate, k = f"{base} ({k})", k + 1
        result.append(candidate)
    return tuple(result)


def printable(text: str) -> str:
    """`text` with the bytes of a file name that are not UTF-8 (surrogate escapes) as U+FFFD.

    Labels go into tables, figures and JSON, which hold text, not bytes.
    """
    return text.encode("utf-8", "surrogateescape").decode("utf-8", "replace")


def survey_fields(
    passes: Sequence[Profile], given: Mapping[str, str | None] | None = None
) -> dict[str, str | None]:
    """The report's header fields: as `given`, else from the files' headers, else None.

    A header field (``meta["header"]`` of a pass, as the readers collect it) matches by its
    name or a usual synonym, case-insensitively (``Section ID`` -> section, ``Profiler`` ->
    device); the first pass that has a field gives it.
    """
    given = dict(given or {})
    unknown = set(given) - set(SURVEY_FIELDS)
    if unknown:
        raise ProfileError(
            f"survey: unknown field(s) {sorted(unknown)}; expected {SURVEY_FIELDS}",
            parameter="survey",
        )
    fields: dict[str, str | None] = {}
    for name in SURVEY_FIELDS:
        if given.get(name):
            fields[name] = str(given[name])
            continue
        keys = (name, *_SURVEY_SYNONYMS[name])
        fields[name] = next(
            (
                str(value).strip()
                for p in passes
                for key, value in dict(p.meta.get("header") or {}).items()
                if str(key).strip().lower() in keys and str(value).strip()
            ),
            None,
        )
    return fields


def labelled(profile: Profile, label: str) -> Profile:
    """`profile` named `label` (the same samples, meta and history)."""
    if profile.name == label:
        return profile
    meta, history = profile.meta, profile.history
    return Profile(profile.elevation, profile.dx, profile.start, label, meta, history=history)
