"""Benchmark: reading and writing CSV, ERD and OpenCRG against pandas / numpy on the same files.

Makes, in a temporary directory, a 4,000,000-sample profile written by `rp.write` as CSV, as
ERD (one channel, and LEFT/RIGHT two channels), as OpenCRG (LDFI text, as `rp.write` writes
it) and as OpenCRG KDBI (big-endian float64, the same header). Each read runs in a fresh
subprocess, best of ``--repeats``; its peak RSS is the child's own ``VmHWM`` (``ru_maxrss``
of a child counts the parent's RSS at the spawn).
The peers read the same bytes:

- CSV: ``pandas.read_csv(engine="c")`` on the file, skipping the comment lines;
- ERD: ``pandas.read_csv(engine="c", sep=" ", skiprows=<header lines>)`` on its data block;
- CRG (text): LDFI fields touch (20 characters each, no separator), which neither
  ``numpy.loadtxt`` nor the C engine of pandas splits; the peer is numpy's own fixed-width
  path, ``numpy.fromfile`` of the data block viewed as records of 20-byte fields and
  ``astype(float64)``; CRG (KDBI): ``numpy.fromfile`` with the header's offset.

Writing (in this process, best of ``--repeats``) is compared with ``DataFrame.to_csv`` with
the same number format (pandas writes floats as their shortest round-trip text, as `repr`
does and as our writers do): distance and elevation columns for CSV, space-separated
channels for ERD, the three long sections for CRG.
KDBI is written by ``rp.write(..., data_format="KDBI")`` and compared with numpy writing the
same bytes (the text file's header with ``#:KDBI``, ``astype(">f8").tobytes()`` of the
records and the NaN padding); the two files must be equal, byte for byte.

The memory goal is peak RSS while reading <= 3 x the file's float64 arrays + the
interpreter (the RSS of a child that imports roadprofile, numpy and pandas and reads
nothing). The children import roadprofile.io before the clock starts, as the peers' numpy
and pandas are imported (the start-up of the command is ``bench_startup.py``'s); each row
gives the wall time and, less disturbed by other work on a shared machine, the CPU time.
Run: ``python benchmarks/bench_io.py [--rows N] [--repeats R] [--only csv,erd,...]``
(default 5 repeats: on a virtual machine one read in a fresh process can take up to twice
its best, ours and the peers' alike, in the first touch of memory described below); quick:
``python benchmarks/bench_io.py --quick`` (20,000 rows, one run of each).

On a virtual machine whose host reclaims the guest's free memory (free page reporting, as
Firecracker does), the first touch of fresh memory is slow, and slower still for the
transparent huge pages numpy asks for on arrays of 4 MB and more: reads then cost more
the more fresh memory they touch (ours and the peers' alike). ``NUMPY_MADVISE_HUGEPAGE=0``
(numpy's own switch) turns the huge pages off for a comparison.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _harness import child_report, measure, measure_child

ROWS = 4_000_000
DX = 0.25


def _child(argv: list[str]) -> None:
    """In a fresh process: run one read, report its wall and CPU time and peak RSS."""
    kind, path, *rest = argv
    import pandas as pd

    import roadprofile as rp
    import roadprofile.io  # noqa: F401  (the readers' modules: start-up is bench_startup's)

    start, cpu = time.perf_counter(), time.process_time()
    if kind == "baseline":
        pass
    elif kind == "rp":
        options = dict(item.split("=", 1) for item in rest)
        if "channel" in options:
            rp.read(path, channel=options["channel"])
        else:
            rp.read(path)
    elif kind == "channels":  # every channel, as the survey reads two-track files
        rp.read_channels(path)
    elif kind == "pandas":
        skip, sep = int(rest[0]), rest[1]
        sep = {"space": " ", "ws": r"\s+", "comma": ","}[sep]
        header = 0 if rest[2] == "header" else None
        exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        pd.read_csv(path, skiprows=skip, sep=sep, header=header, engine="c", **exact)
    elif kind == "fixed":  # fixed-width text records of `count` fields of `width` bytes
        offset, count, width = (int(v) for v in rest)
        data = np.fromfile(path, dtype=np.uint8, offset=offset)
        cells = [(f"f{i}", f"S{width}") for i in range(count)] + [("end", "S1")]
        records = np.frombuffer(data.data, dtype=np.dtype(cells))
        np.column_stack([records[f"f{i}"].astype(np.float64) for i in range(count)])
    elif kind == "fromfile":
        np.fromfile(path, dtype=">f8", offset=int(rest[0])).astype(np.float64)
    else:
        raise SystemExit(f"unknown child {kind}")
    # the peak RSS is this process's own VmHWM (its ru_maxrss would count the parent's)
    child_report(time.perf_counter() - start, time.process_time() - cpu)


def run(args: list[str], repeats: int) -> tuple[float, float, float]:
    """(best wall time [s], best CPU time [s], peak RSS [MiB]) of a child, best of `repeats`.

    The CPU time (user and system, of the child alone) is less disturbed than the wall time
    by other work on a shared machine.
    """
    timing = measure_child([sys.executable, __file__, "--child", *args], repeats=repeats)
    return timing.best, timing.best_cpu, timing.rss_mb


def best_of(repeats: int, function) -> float:
    """Best wall time [s] of `function()` in this process."""
    return measure(function, repeats=repeats).best


def header_lines(path: Path, marker: bytes) -> int:
    """How many lines up to and including the first line starting with `marker`."""
    with open(path, "rb") as stream:
        for number, line in enumerate(stream, 1):
            if line.startswith(marker):
                return number
    raise SystemExit(f"{path}: no {marker!r} line")


def data_offset(path: Path) -> int:
    """The byte offset of an OpenCRG file's data (after the $$$$ line)."""
    data = path.read_bytes()
    return data.index(b"\n", data.index(b"\n$$$$") + 1) + 1


def kdbi(text_path: Path, path: Path, columns: list[np.ndarray]) -> int:
    """An OpenCRG KDBI file with the header of `text_path`; returns the data offset."""
    data = text_path.read_bytes()
    cut = data.index(b"\n$$$$") + 1
    end = data.index(b"\n", cut) + 1
    header = data[:cut].replace(b"#:LDFI", b"#:KDBI") + data[cut:end]
    values = np.column_stack(columns).ravel()
    values = np.concatenate([values, np.full(-values.size % 10, np.nan)])
    path.write_bytes(header + values.astype(">f8").tobytes())
    return len(header)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=ROWS)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--only", default="", help="comma-separated cases (csv,erd,erd2,crg,kdbi)")
    parser.add_argument("--quick", action="store_true", help="20,000 rows, one run of each")
    options = parser.parse_args()
    if options.quick:
        options.rows, options.repeats = 20_000, 1
    import pandas as pd

    import roadprofile as rp

    n, repeats = options.rows, options.repeats
    only = set(filter(None, options.only.split(",")))
    rng = np.random.default_rng(1)
    left = np.cumsum(rng.normal(0, 1e-3, n))
    right = left + rng.normal(0, 1e-3, n)
    p = rp.Profile(left, DX, 10.0, name="LEFT")
    q = rp.Profile(right, DX, 10.0, name="RIGHT")
    x = p.distance

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        base_rss = run(["baseline", "-"], 1)[2]
        print(f"{n} rows; interpreter (roadprofile, numpy, pandas imported): {base_rss:.0f} MiB")
        print("times: best of fresh processes (reads), of calls here (writes); peak RSS: each "
              "fresh process's own VmHWM")
        print(
            f"{'case':8} {'read s':>7} {'peer s':>7} {'ratio':>6} {'cpu s':>6} {'peer':>6} "
            f"{'ratio':>6} {'RSS MB':>7} {'arrays MB':>9} {'(RSS-base)/arrays':>18} | "
            f"{'write s':>7} {'peer s':>7} {'ratio':>6}"
        )

        def row(name, ours, peer, arrays, write=""):
            (read_t, read_cpu, rss), (peer_t, peer_cpu, _) = ours, peer
            print(
                f"{name:8} {read_t:7.2f} {peer_t:7.2f} {read_t / peer_t:6.2f} {read_cpu:6.2f} "
                f"{peer_cpu:6.2f} {read_cpu / peer_cpu:6.2f} {rss:7.0f} {arrays:9.0f} "
                f"{(rss - base_rss) / arrays:18.2f} | {write}"
            )

        cases = []
        # name, profiles, file, read options, float64 arrays read [MB], peer read, peer write
        csv = root / "road.csv"
        cases.append((
            "csv", p, csv, [], 2 * n * 8,
            lambda f: [["pandas", str(f), str(header_lines(f, b"distance") - 1), "comma",
                        "header"]],
            lambda f: pd.DataFrame({"distance_m": x, "elevation_m": left}).to_csv(
                f, index=False),
        ))
        erd = root / "road.erd"
        cases.append((
            "erd", p, erd, [], n * 8,
            lambda f: [["pandas", str(f), str(header_lines(f, b"END")), "space", "none"]],
            lambda f: pd.DataFrame({"z": left}).to_csv(f, index=False, header=False,
                                                       lineterminator="\r\n"),
        ))
        erd2 = root / "road2.erd"
        cases.append((
            "erd2", [p, q], erd2, ["channel=RIGHT"], 2 * n * 8,
            lambda f: [["pandas", str(f), str(header_lines(f, b"END")), "space", "none"]],
            lambda f: pd.DataFrame({"l": left, "r": right}).to_csv(
                f, sep=" ", index=False, header=False, lineterminator="\r\n"),
        ))
        crg = root / "road.crg"
        cases.append((
            "crg", p, crg, [], 3 * n * 8,
            lambda f: [["fixed", str(f), str(data_offset(f)), "3", "20"]],
            lambda f: pd.DataFrame({"a": left, "b": left, "c": left}).to_csv(
                f, sep=" ", index=False, header=False),
        ))
        for name, profiles, path, read_options, array_bytes, peer_read, peer_write in cases:
            if only and name not in only and not (name == "crg" and "kdbi" in only):
                continue
            write_t = best_of(repeats, lambda: rp.write(profiles, path))  # noqa: B023
            peer_w = best_of(repeats, lambda: peer_write(root / "peer.txt"))  # noqa: B023
            arrays = array_bytes / 2**20
            if not only or name in only:
                ours = run(["rp", str(path), *read_options], repeats)
                peer = min((run(args, repeats) for args in peer_read(path)), key=lambda r: r[0])
                written = f"{write_t:7.2f} {peer_w:7.2f} {write_t / peer_w:6.2f}"
                row(name, ours, peer, arrays, written)
            if name == "erd2":  # both channels (read_channels), against the same peer
                row("erd2 all", run(["channels", str(path)], repeats), peer, arrays)
            if name == "crg" and (not only or "kdbi" in only):
                binary, peer_file = root / "road_kdbi.crg", root / "peer_kdbi.crg"
                write_t = best_of(repeats, lambda f=binary: rp.write(p, f, data_format="KDBI"))
                peer_w = best_of(
                    repeats, lambda t=path, f=peer_file: kdbi(t, f, [left, left, left])
                )
                offset = kdbi(path, peer_file, [left, left, left])
                if binary.read_bytes() != peer_file.read_bytes():
                    raise SystemExit("rp.write(data_format='KDBI') differs from numpy's file")
                ours = run(["rp", str(binary)], repeats)
                written = f"{write_t:7.2f} {peer_w:7.2f} {write_t / peer_w:6.2f}"
                peer = run(["fromfile", str(binary), str(offset)], repeats)
                row("kdbi", ours, peer, arrays, written)
            print(f"{'':8} file {path.stat().st_size / 2**20:.0f} MB", flush=True)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        _child(sys.argv[2:])
    else:
        main()
