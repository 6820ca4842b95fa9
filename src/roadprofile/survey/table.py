"""The survey's table: its columns, rows packed for transfer, atomic Parquet/CSV writing
and reading, the per-file parts that ``--resume`` picks up, and its US customary columns.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from roadprofile.io.atomic import atomic_write_bytes, check_folder
from roadprofile.profile import ProfileError
from roadprofile.unitsystem import check_units, convert_name

__all__ = [
    "Block",
    "COLUMNS",
    "LABELS",
    "TEXT_COLUMNS",
    "US_COLUMNS",
    "frame",
    "blocks",
    "frame_blocks",
    "is_missing",
    "pack",
    "part_path",
    "read_part",
    "read_table",
    "table_text",
    "unpack",
    "write_part",
    "with_units",
    "write_table",
]

#: The columns of the table, in order.
COLUMNS = (
    "source",
    "section",
    "lane",
    "direction",
    "track",
    "start_m",
    "end_m",
    "iri_m_per_km",
    "ride_number",
    "mri_m_per_km",
    "hri_m_per_km",
    "filled_m",
    "gd_n0_m3",
    "w",
    "iso8608_class",
    "excluded",
    "error",
)
#: Columns of text (None where there is no value); the others are float64 (NaN).
TEXT_COLUMNS = (
    "source",
    "section",
    "lane",
    "direction",
    "track",
    "iso8608_class",
    "excluded",
    "error",
)
#: The label columns a source may give (a manifest's): section, lane and direction.
LABELS = ("section", "lane", "direction")
#: The columns `with_units` adds in US customary units, after `COLUMNS`: (US, SI, factor).
US_COLUMNS = tuple(
    (us, si, factor) for si in COLUMNS for us, factor in [convert_name(si)] if factor != 1.0
)


def frame(rows: list[dict]):
    """The table of `rows` (dicts keyed by `COLUMNS`), with the same columns and dtypes
    however it was made: `frame_blocks` of their `Block`."""
    return frame_blocks([Block.of(rows)])


def frame_blocks(found: list[Block]):
    """The table of the rows of `found`, one `Block` a file, in order: each number column
    one float64 array, each text column of object dtype (None where empty).

    Its text is `table_text`: a file name that is not UTF-8 is written with ``\\xNN``.
    """
    import pandas as pd

    data = {}
    for column in COLUMNS:
        if column in TEXT_COLUMNS:
            data[column] = pd.Series(_text_column(found, column), dtype=object)
        else:
            parts = [block.columns[column] for block in found]
            numbers = np.concatenate(parts) if parts else np.empty(0)
            data[column] = pd.Series(numbers, dtype="float64")
    return pd.DataFrame(data, columns=list(COLUMNS))


def _text_column(found: list[Block], column: str) -> list:
    """The cells of text `column` of the blocks `found`, in order (`_cell`).

    A file's source and labels are the same text on each of its rows, and an empty column
    is None on each: such a column of a block is made once (its cell repeated), not cell
    by cell; the texts are `table_text` of each, made once (memoised in ``cells``).
    """
    cells: dict = {}
    values: list = []
    for block in found:
        texts = block.columns[column]
        if not texts:
            continue
        first = texts[0]
        if texts.count(first) == len(texts):  # one text (or None) on every row
            values.extend([None if first is None else _cell(first, cells)] * len(texts))
        else:
            values.extend(v if v is None else _cell(v, cells) for v in texts)
    return values


class Block:
    """The rows of one file by column: what a worker sends back, a part holds and the table
    is made of.

    A float64 array per number column (NaN where empty) and a list per text column (None
    where empty), each `count` long. Dicts, one per row, cost the survey's process about
    half a millisecond a file to make, write as a part and put into the table (537 us);
    columns about half that (283 us, most of it the part's file).
    """

    __slots__ = ("count", "columns")

    def __init__(self, count: int, columns: Mapping[str, Any]) -> None:
        self.count, self.columns = int(count), dict(columns)

    @classmethod
    def of(cls, rows: list[dict]) -> Block:
        """The block of `rows` (dicts keyed by `COLUMNS`, a missing key empty)."""
        columns: dict[str, Any] = {}
        for column in COLUMNS:
            values = [row.get(column) for row in rows]
            if column in TEXT_COLUMNS:
                columns[column] = [v if v is None or type(v) is str else _text(v) for v in values]
            else:
                columns[column] = _floats(values)
        return cls(len(rows), columns)

    def rows(self) -> list[dict]:
        """The rows as dicts keyed by `COLUMNS` (floats as Python floats)."""
        columns = [
            self.columns[c] if c in TEXT_COLUMNS else np.asarray(self.columns[c]).tolist()
            for c in COLUMNS
        ]
        return [dict(zip(COLUMNS, values, strict=True)) for values in zip(*columns, strict=True)]

    @property
    def failed(self) -> bool:
        """Whether a row is an error row (a file that could not be surveyed)."""
        return any(self.columns["error"])


def _floats(values: list) -> np.ndarray:
    """A number column: NaN for None and NaN, else ``float(v)``."""
    try:
        return np.array(values, dtype=np.float64)  # the same, in one C loop
    except (TypeError, ValueError):
        return np.array([math.nan if is_missing(v) else float(v) for v in values])


def _cell(value, cells: dict):
    """A text cell: None for a NaN, else `table_text` of its text (memoised in `cells`)."""
    if isinstance(value, float) and math.isnan(value):
        return None
    try:
        return cells[value]
    except KeyError:
        cell = cells[value] = table_text(str(value))
        return cell
    except TypeError:  # unhashable: not memoised
        return table_text(str(value))


def table_text(text: str) -> str:
    """`text` as a cell of the table: valid UTF-8, whatever the file names were.

    A file name that is not UTF-8 reaches Python with its undecodable bytes as lone
    surrogates (`os.fsdecode`), which neither Parquet nor a UTF-8 CSV can hold; they are
    written as ``\\xNN`` (Python's ``backslashreplace``): ``b"run\\xff.csv"`` is the cell
    ``run\\xff.csv``, the same in the table `survey` returns, in its Parquet and CSV files
    and in its parts. (A name that holds a backslash and ``xNN`` itself reads the same.)
    Every other text is left as it is.
    """
    if text.isascii():
        return text
    try:
        raw = text.encode("utf-8", "surrogateescape")
    except UnicodeEncodeError:  # a surrogate no file name gives: escape the code point
        return text.encode("utf-8", "backslashreplace").decode("utf-8")
    return raw.decode("utf-8", "backslashreplace")


def with_units(table, units: str = "si"):
    """The survey table in `units`: for ``"us"``, every SI column kept and the US ones added.

    The SI columns stay first and as they are (one schema for every reader); ``"us"``
    appends `US_COLUMNS`: ``start_ft``, ``end_ft``, ``iri_in_per_mi``, ``mri_in_per_mi``,
    ``hri_in_per_mi``, ``filled_ft`` (`roadprofile.unitsystem.convert_name`).

    Parameters
    ----------
    table : pandas.DataFrame
        A table of `COLUMNS` (`roadprofile.survey`).
    units : {"si", "us"}

    Returns
    -------
    pandas.DataFrame
        `table` itself for ``"si"``; else a new table.
    """
    if check_units(units) == "si":
        return table
    out = table.copy()
    for us, si, factor in US_COLUMNS:
        out[us] = table[si] * factor
    return out


def is_missing(value) -> bool:
    """True for None and a float NaN: an empty cell of the table."""
    return value is None or (isinstance(value, float) and math.isnan(value))


def part_path(folder: Path, path: str, options: Mapping[str, Any]) -> Path:
    """The part of the file `path` surveyed with `options`, in `folder`.

    A part is of one file surveyed with these options: other options, another part.
    """
    key = json.dumps([os.path.abspath(path), options], sort_keys=True, default=str)
    digest = hashlib.sha256(key.encode("utf-8", "surrogateescape")).hexdigest()[:24]
    return folder / f"{digest}.json"


def has_pyarrow() -> bool:
    """Whether pyarrow's Parquet writer is installed.

    Imported here: `check_writable` asks before a survey's first file, and the survey's
    workers start beside it, so the import (0.05-0.13 s, with pyarrow itself) is not one
    more wait after the last file.
    """
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


#: The number columns of a part, in `COLUMNS` order (the others are `TEXT_COLUMNS`).
_PART_NUMBERS = tuple(column for column in COLUMNS if column not in TEXT_COLUMNS)
_PART_FORMAT = "roadprofile-survey-part/2"


def write_part(path: Path, rows: Block | list[dict]) -> None:
    """Write the rows of one file (a `Block`, or dicts) as a part, atomically (as
    `write_table`).

    A part is a small JSON file: the text columns as lists, the number columns as the
    little-endian float64 bytes of a rows x columns array (base64), which keep every bit
    and cost microseconds, where formatting each float as JSON text cost a third of a
    millisecond a file in the survey's process.

    Atomic but not flushed to disk (``durable=False``): two ``fsync`` per file cost 3-20
    ms of the survey's process each, more than the file's survey, and a part a power cut
    spoilt is no part to `read_part` (which checks it), so its file is surveyed again.
    What killed writers left in the folder is not looked for here: the survey does it
    once, as it opens the folder (a sweep per part read the whole folder each time).
    """
    block = rows if isinstance(rows, Block) else Block.of(rows)
    numbers = np.empty((block.count, len(_PART_NUMBERS)), dtype="<f8")
    for j, column in enumerate(_PART_NUMBERS):
        numbers[:, j] = block.columns[column]
    document = {
        "format": _PART_FORMAT,
        "columns": list(COLUMNS),
        "rows": block.count,
        "text": {column: block.columns[column] for column in TEXT_COLUMNS},
        "numbers": base64.b64encode(numbers.tobytes()).decode("ascii"),
    }
    text = json.dumps(document, ensure_ascii=True)
    # the folder is swept once, by the survey that opens it (`roadprofile.io.atomic.sweep_stale`)
    atomic_write_bytes(path, text.encode("ascii"), durable=False, sweep=False)


def read_part(path: Path) -> Block | None:
    """The rows of a part at `path` (a `Block`), or None if there is none (or it is not
    one: another version's, truncated, or not a part at all; its file is surveyed again)."""
    try:
        found = json.loads(path.read_bytes())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):  # unreadable, or not a part: the file is surveyed again
        return None
    if (
        not isinstance(found, dict)
        or found.get("format") != _PART_FORMAT
        or found.get("columns") != list(COLUMNS)
    ):
        return None
    try:
        count = int(found["rows"])
        raw = base64.b64decode(found["numbers"], validate=True)
        numbers = np.frombuffer(raw, dtype="<f8").reshape(count, len(_PART_NUMBERS))
        text = {column: list(found["text"][column]) for column in TEXT_COLUMNS}
        if any(len(values) != count for values in text.values()):
            return None
    except (KeyError, TypeError, ValueError):
        return None
    if any(v is not None and type(v) is not str for values in text.values() for v in values):
        return None  # text cells are text or empty
    floats = {column: numbers[:, j].astype(np.float64) for j, column in enumerate(_PART_NUMBERS)}
    found = {**text, **floats}
    return Block(count, {column: found[column] for column in COLUMNS})


def _read(path: Path):
    import pandas as pd

    if path.suffix == ".parquet":
        return pd.read_parquet(path)
    return pd.read_csv(
        path,
        dtype={c: str for c in TEXT_COLUMNS},
        keep_default_na=False,
        na_values={c: [""] for c in COLUMNS},
        float_precision="round_trip",
    )


def read_table(path: str | os.PathLike):
    """A table `write_table` wrote (Parquet or CSV), with the columns and dtypes of `survey`
    (and the `US_COLUMNS` of a table written in US customary units, `with_units`)."""
    path = Path(path)
    if not path.exists():
        raise ProfileError(f"{path}: no such file")
    found = _read(path)
    table = frame(found.to_dict("records"))
    return with_units(table, "us") if {us for us, _, _ in US_COLUMNS} <= set(found) else table


def check_writable(path: str | os.PathLike) -> Path:
    """`path` as a table `write_table` can write, checked before any work is done.

    Raises
    ------
    ProfileError
        For a Parquet file (``.parquet``, ``.pq``) without pyarrow installed, and for a
        folder that does not exist (`roadprofile.io.atomic.check_folder`: never created).
    """
    path = check_folder(path)
    if path.suffix.lower() in (".parquet", ".pq") and not has_pyarrow():
        raise ProfileError(
            f"{path}: writing Parquet needs pyarrow (pip install 'roadprofile-lab[parquet]'); "
            "or write a .csv"
        )
    return path


def write_table(table, path: str | os.PathLike) -> Path:
    """Write a survey table atomically: Parquet (pyarrow) for ``.parquet``, else CSV.

    The file appears complete or not at all: the bytes go to a hidden temporary file
    beside it, flushed to disk, then renamed onto `path`.
    """
    path = check_writable(path)
    table = _text_cells(table)
    buffer = io.BytesIO()
    if path.suffix.lower() in (".parquet", ".pq"):
        table.to_parquet(buffer, index=False, engine="pyarrow")
    else:
        buffer.write(table.to_csv(index=False).encode("utf-8"))
    atomic_write_bytes(path, buffer.getvalue())
    return path


def _text_cells(table):
    """`table` with the text of its `TEXT_COLUMNS` as `table_text` (a copy if changed)."""
    changed = {}
    for column in TEXT_COLUMNS:
        if column in table.columns:
            values = table[column].tolist()
            # a column repeats a few texts (a file's name on each of its rows): each once
            cells = {v: table_text(v) for v in set(values) if isinstance(v, str)}
            if any(cell != text for text, cell in cells.items()):
                changed[column] = [cells.get(v, v) if isinstance(v, str) else v for v in values]
    return table.assign(**changed) if changed else table


def pack(results: list[list[dict]]) -> dict[str, Any]:
    """The rows of each file of a batch by column (`blocks` and `unpack` give them back)."""
    batch = Block.of([row for rows in results for row in rows])
    return {"rows_per_file": [len(rows) for rows in results], **batch.columns}


def _text(value) -> str | None:
    return None if is_missing(value) else str(value)


def blocks(packed: Mapping[str, Any]) -> list[Block]:
    """The `Block` of each file of a batch `survey_files` packed."""
    found, start = [], 0
    for count in packed["rows_per_file"]:
        stop = start + count
        columns = {
            c: packed[c][start:stop] if c in TEXT_COLUMNS else np.asarray(packed[c])[start:stop]
            for c in COLUMNS
        }
        found.append(Block(count, columns))
        start = stop
    return found


def unpack(packed: Mapping[str, Any]) -> list[list[dict]]:
    """The rows of each file of a batch `survey_files` packed (dicts keyed by `COLUMNS`)."""
    return [block.rows() for block in blocks(packed)]
