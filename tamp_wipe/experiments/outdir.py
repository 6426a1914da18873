"""The ``--out`` folder of an ``eval`` run: refuse, start, resume, and mark partial output.

A run folder holds the trials journal (:mod:`tamp_wipe.experiments.journal`), the
experiment's report files and ``summary.json``. While a run has not written its whole
report, a ``PARTIAL`` file says so, how many trials are done and the commands that finish
or restart it; ``summary.json`` then has ``"partial": true`` and ``report.md`` starts with
a line saying the report covers part of the trials. :func:`open_run` decides what may
happen to a folder: an empty or missing one starts a run; a non-empty one is refused with
what it holds unless ``force`` (start again) or ``resume`` (continue the journal's run,
only if its identity is this run's).
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from pathlib import Path

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments.base import TrialResult
from tamp_wipe.experiments.journal import (
    JOURNAL_NAME,
    JournalError,
    JournalWriter,
    RunIdentity,
    read_journal,
)

PARTIAL_NAME = "PARTIAL"
"""The marker file of a folder whose report does not cover every trial (or is missing)."""


@dataclass(frozen=True)
class OpenRun:
    """A run folder ready for trials.

    Attributes:
        path: The folder.
        writer: The journal, locked for this run.
        kept: Trials an earlier run of the same identity finished (resume), by index.
    """

    path: Path
    writer: JournalWriter
    kept: tuple[TrialResult, ...]


def open_run(path: Path, identity: RunIdentity, *, force: bool = False, resume: bool = False) -> OpenRun:
    """Open ``path`` for the run ``identity``: start it, or continue it with ``resume``.

    Args:
        path: The ``--out`` folder (created when missing).
        identity: The run about to be made.
        force: Start again in a non-empty folder (its journal is emptied).
        resume: Keep the trials of the folder's journal when it is this run's; a missing or
            empty folder starts the run.

    Returns:
        The folder with its locked journal and the trials already done.

    Raises:
        InvalidArgument: ``path`` is a file; it is not empty and neither flag allows it
            (the message says what it holds and what to pass); ``resume`` on a folder
            without a journal or of another run (the message says what differs); the
            journal is corrupt or in use by another run.
    """
    if force and resume:
        raise InvalidArgument("pass --resume or --force, not both")
    if path.exists() and not path.is_dir():
        raise InvalidArgument(f"{path} is a file, not a folder")
    journal = path / JOURNAL_NAME
    nonempty = path.is_dir() and any(path.iterdir())
    if nonempty and not force and not resume:
        raise InvalidArgument(f"{path} {describe(path)}")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidArgument(f"{path}: cannot create the output folder: {exc.strerror or exc}") from None
    if resume and journal.exists():
        writer, kept = JournalWriter.resume(journal, identity)
        return OpenRun(path, writer, kept)
    if resume and nonempty:
        raise InvalidArgument(f"cannot resume {path}: it has no trials journal ({JOURNAL_NAME}); "
                              "pass --force to start again")
    return OpenRun(path, JournalWriter.start(journal, identity), ())


def describe(path: Path) -> str:
    """What a non-empty folder holds and what to pass, as the end of a sentence naming it."""
    journal = path / JOURNAL_NAME
    if not journal.exists():
        names = sorted(p.name for p in path.iterdir())
        shown = ", ".join(names[:4]) + (", ..." if len(names) > 4 else "")
        what = "an eval run without a trials journal" if "summary.json" in names else "no eval run"
        count = f"{len(names)} {'entry' if len(names) == 1 else 'entries'}"
        return f"is not empty ({count}: {shown}) and holds {what}; pass --force to overwrite it"
    try:
        contents = read_journal(journal)
    except JournalError as exc:
        return f"holds an unreadable trials journal ({exc}); pass --force to start again"
    ident, done = contents.identity, len(contents.results)
    if done < ident.tasks or (path / PARTIAL_NAME).exists():
        report = "a report of those" if (path / "report.md").exists() and done else "no report"
        return (f"holds a partial run of eval {ident.experiment} ({done} of {ident.tasks} tasks done, "
                f"{report}); pass --resume to finish it or --force to start again")
    return (f"holds a finished run of eval {ident.experiment} ({ident.tasks} tasks); "
            "pass --force to overwrite it")


def mark_partial(path: Path, *, experiment: str, done: int, tasks: int, command: str, why: str,
                 note: str = "") -> Path:
    """Write the ``PARTIAL`` marker: what is done, why the run stopped, how to go on (and ``note``)."""
    lines = [
        f"tamp-wipe eval {experiment}: partial run, {done} of {tasks} tasks done ({why})",
        f"The finished trials are in {JOURNAL_NAME}; report.md, the CSV files and summary.json, "
        "where present, cover only them.",
        *([note] if note else []),
        f"Finish it:    {command} --resume",
        f"Start again:  {command} --force",
        "",
    ]
    marker = path / PARTIAL_NAME
    tmp = path / f".{PARTIAL_NAME}.tmp"
    tmp.write_text("\n".join(lines), encoding="utf-8")
    os.replace(tmp, marker)
    return marker


def clear_partial(path: Path) -> None:
    """Remove the ``PARTIAL`` marker (the report now covers every trial)."""
    with contextlib.suppress(FileNotFoundError):
        (path / PARTIAL_NAME).unlink()


def note_partial_report(report: Path, *, done: int, tasks: int, command: str) -> None:
    """Put a line at the top of ``report.md`` saying it covers ``done`` of ``tasks`` trials."""
    if not report.is_file():
        return
    text = report.read_text(encoding="utf-8")
    line = (f"> **Partial run: this report covers {done} of {tasks} tasks.** "
            f"Finish it with `{command} --resume`.\n\n")
    report.write_text(line + text, encoding="utf-8")
