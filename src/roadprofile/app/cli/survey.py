"""``roadprofile survey``: a network's table of a row per file, track and segment."""

from __future__ import annotations

import argparse
import sys

from roadprofile.app.cli import exclusions, inputs
from roadprofile.app.cli.options import STDIO
from roadprofile.app.cli.status import ExitStatus
from roadprofile.app.cli.wording import UsageError
from roadprofile.profile import ProfileError

__all__ = ["run"]


def _read_options(args: argparse.Namespace) -> dict:
    if args.channel is not None:
        raise UsageError(
            "--channel: survey takes every channel of each file; pick channels with the "
            "'channel' column of a manifest CSV"
        )
    options = inputs.read_options(args)
    if args.format is not None:
        options["format"] = args.format
    return {k: v for k, v in options.items() if v is not None}


def parts_dir(output: str):
    """The hidden folder beside the table where a survey keeps a part per finished file."""
    from pathlib import Path

    target = Path(output)
    return target.parent / f".{target.name}.parts"


def _parts(output: str, resume: bool):
    """The hidden parts directory beside the output; without --resume, a fresh one."""
    import shutil
    from pathlib import Path

    if output == STDIO:
        if resume:
            raise UsageError("--resume: needs an output file (-o FILE) to keep parts beside")
        return None
    target = Path(output)
    if target.is_dir():
        raise UsageError(f"-o: {output} is a directory; give a .parquet or .csv file")
    parts = parts_dir(output)
    if not resume and parts.exists():
        shutil.rmtree(parts)
    return parts


def _kept(exc: Exception, parts) -> str:
    """The message of a lost cluster, with the files kept and how to go on."""
    message = str(exc).removeprefix("scheduler: ")
    if parts is None:
        return f"{message}; nothing is kept with -o -"
    done = sum(1 for _ in parts.glob("*.*")) if parts.is_dir() else 0
    return (
        f"{message}; the {done} file(s) done are kept: run it again with --resume to go on "
        "from there"
    )


def run(args: argparse.Namespace) -> ExitStatus:
    """``survey``: write the table, then its summary; exit 3 if some files are error rows."""
    if args.scheduler is None and args.workers != 1:
        from roadprofile.survey.startup import start_command_workers

        start_command_workers()  # the workers' imports beside this process's
        # not pandas: the workers' fork server is ready before this process could import
        # it, so it comes once they have their files (`roadprofile.survey.executors`)
    import shutil

    import roadprofile as rp
    from roadprofile.app import documents, text
    from roadprofile.app.progress import bar
    from roadprofile.survey import connect, write_table
    from roadprofile.survey.cluster import ClusterError, close, scheduler_endpoint
    from roadprofile.survey.table import check_writable

    if args.scheduler is not None:
        scheduler_endpoint(args.scheduler)  # '', tls://, ucx://: refused before anything
    if args.scheduler is not None and args.workers is not None:
        raise UsageError("--workers: not used with --scheduler (the cluster's workers work)")
    if args.output == STDIO and args.json:
        raise UsageError("--json: stdout carries the table with -o -; leave --json out")
    read_options = _read_options(args)
    left_out = exclusions.every_file(args)  # bad stretches: refused before any file is read
    if args.output != STDIO:
        check_writable(args.output)  # a missing pyarrow is told before any file is read
    parts = _parts(args.output, args.resume)
    surveyed = False
    try:
        client = connect(args.scheduler) if args.scheduler is not None else None  # '': refused
        try:
            table = rp.survey(
                args.paths,
                segment_length=args.segment,
                class_window=args.class_window,
                executor=client,
                workers=args.workers,
                read_options=read_options,
                progress=lambda done: bar(done, "surveying"),
                parts=parts,
                allow_outside=args.allow_outside,
                units=args.system,  # us: the SI columns, then the US ones (start_ft, ...)
                exclusions=left_out,
            )
        except ClusterError as exc:  # every worker or the scheduler lost: say what is kept
            raise UsageError(f"--scheduler: {_kept(exc, parts)}") from exc
        finally:
            if client is not None:
                close(client)
        surveyed = True
        if args.output == STDIO:
            sys.stdout.write(table.to_csv(index=False))
        else:
            write_table(table, args.output)
    except KeyboardInterrupt:
        raise  # the parts are what --resume goes on from
    except BaseException as exc:
        # kept only for a survey stopped by its executor (a lost cluster: --resume goes
        # on); after the survey (the table cannot be written) or a bug: nothing left
        stopped = isinstance(exc, (ProfileError, OSError, UsageError))
        if parts is not None and (surveyed or not stopped):
            shutil.rmtree(parts, ignore_errors=True)
        elif parts is not None and parts.is_dir() and not any(parts.iterdir()):
            parts.rmdir()  # nothing to go on from
        raise
    if parts is not None:
        shutil.rmtree(parts, ignore_errors=True)
    document = documents.survey_document(
        table,
        output=args.output,
        segment_length=args.segment,
        class_window=args.class_window,
        units=args.system,
        notes=["km and km per class count each file once, by its first track"],
    )
    if args.json:
        print(documents.dumps(document))
    else:
        summary = text.survey_text(document)
        print(summary, file=sys.stderr if args.output == STDIO else sys.stdout)
    return ExitStatus.SOME_FAILED if document["n_failed"] else ExitStatus.OK
