"""The trials journal of an ``eval`` run: every finished trial, written durably as it ends.

``journal.jsonl`` in the output folder holds one JSON object per line: first a header with
the run's identity (:class:`RunIdentity`: experiment, options, seed, ``--trials`` and a
digest of the trial specs), then one record per finished trial (index, rows, extra, wall
time), appended, flushed and fsynced the moment the trial ends, in the order trials end.
A run stopped at any moment (Ctrl-C, SIGTERM, a crash, a power cut) keeps every trial it
finished; a last line cut short by the stop is dropped on reading. ``tamp-wipe eval
--resume`` reads the journal back, checks that the identity matches and runs only the
trials that are missing (:mod:`tamp_wipe.experiments.outdir`).

Rows and extra data go through JSON on the way in (NaN and infinities kept, numpy values
as Python values, tuples as lists), and the report is always written from what the journal
holds, so a resumed run and an uninterrupted one report the same values.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument, TampWipeError
from tamp_wipe.experiments.base import TrialResult, TrialSpec

JOURNAL_NAME = "journal.jsonl"
"""The journal's file name inside ``--out``."""

FORMAT = "tamp-wipe eval journal"
"""The header's ``format`` value."""

VERSION = 1
"""The header's ``version``; a reader refuses other versions."""


class JournalError(InvalidArgument):
    """A journal cannot be read, or is in use by another run."""


class JournalWriteError(TampWipeError):
    """A trial could not be written to the journal (disk full, folder removed, ...)."""


@dataclass(frozen=True)
class RunIdentity:
    """What makes two runs the same run: resuming is allowed only between equal identities.

    The worker count and executor are not part of it: results do not depend on them.

    Attributes:
        experiment: Experiment name.
        options: The experiment's validated options, as JSON values.
        seed: The run's seed.
        trials: The ``--trials`` value.
        tasks: Number of trial specs.
        specs_digest: SHA-256 (16 hex digits) of every spec (index, seed, parameters).
    """

    experiment: str
    options: Mapping[str, Any]
    seed: int
    trials: int
    tasks: int
    specs_digest: str

    @classmethod
    def of(cls, experiment: str, options: Mapping[str, Any], seed: int, trials: int,
           specs: Sequence[TrialSpec]) -> RunIdentity:
        """The identity of the run of ``specs``."""
        plain = [[s.experiment, s.index, s.seed, s.params] for s in specs]
        digest = hashlib.sha256(_dumps(plain, sort_keys=True).encode()).hexdigest()[:16]
        plain_options = json.loads(_dumps(dict(options), sort_keys=False))
        return cls(experiment, plain_options, int(seed), int(trials), len(specs), digest)

    def to_json(self) -> dict[str, Any]:
        """The header's identity fields."""
        return {"experiment": self.experiment, "options": dict(self.options), "seed": self.seed,
                "trials": self.trials, "tasks": self.tasks, "specs_digest": self.specs_digest}

    @classmethod
    def from_json(cls, obj: Mapping[str, Any]) -> RunIdentity:
        """Read the identity fields of a header.

        Raises:
            KeyError, TypeError, ValueError: A field is missing or of the wrong type.
        """
        options = obj["options"]
        if not isinstance(options, dict) or not isinstance(obj["experiment"], str):
            raise TypeError("experiment must be a string and options an object")
        return cls(obj["experiment"], options, _int(obj["seed"]), _int(obj["trials"]),
                   _int(obj["tasks"]), str(obj["specs_digest"]))

    def difference(self, other: RunIdentity) -> str | None:
        """What differs from ``other`` (``self`` is the one on disk), in a few words; None if equal."""
        if self.experiment != other.experiment:
            return f"it holds eval {self.experiment}, not {other.experiment}"
        if self.seed != other.seed:
            return f"its seed is {self.seed}, not {other.seed}"
        if self.trials != other.trials:
            return f"it was run with --trials {self.trials}, not {other.trials}"
        if self.options != other.options:
            keys = sorted(set(self.options) | set(other.options))
            diff = [f"{k} {self.options.get(k)!r} there, {other.options.get(k)!r} here"
                    for k in keys if self.options.get(k) != other.options.get(k)]
            return "its options differ: " + "; ".join(diff)
        if self.tasks != other.tasks or self.specs_digest != other.specs_digest:
            return "its trial specs differ (the experiment's code changed since)"
        return None


@dataclass(frozen=True)
class JournalContents:
    """What a journal holds.

    Attributes:
        identity: The run's identity from the header.
        results: The finished trials, by index (the first record of an index wins).
        good_bytes: Length of the well-formed part of the file (a torn last line excluded).
    """

    identity: RunIdentity
    results: tuple[TrialResult, ...]
    good_bytes: int


def read_journal(path: Path) -> JournalContents:
    """Read a journal; a last line without its newline or unreadable is a torn write and dropped.

    Raises:
        JournalError: No header, a header of another format or version, or a corrupt line
            before the last one.
    """
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise JournalError(f"{path}: cannot read the journal: {exc.strerror or exc}") from None
    lines = data.split(b"\n")
    # The piece after the last newline is empty for a whole file and a torn write otherwise.
    complete = lines[:-1]
    if not complete:
        raise JournalError(f"{path}: the journal has no header line")
    identity = _header(path, complete[0])
    good = len(complete[0]) + 1
    seen: dict[int, TrialResult] = {}
    for n, line in enumerate(complete[1:], start=2):
        try:
            result = _decode_record(line, identity.tasks)
        except (ValueError, TypeError, KeyError) as exc:
            if n == len(complete):  # a torn last record that happens to end in a newline
                break
            raise JournalError(f"{path}: line {n} is not a trial record ({exc})") from None
        seen.setdefault(result.index, result)
        good += len(line) + 1
    return JournalContents(identity, tuple(sorted(seen.values(), key=lambda r: r.index)), good)


class JournalWriter:
    """Appends trial records to a journal it holds an exclusive lock on.

    Open it with :meth:`start` (a new journal) or :meth:`resume`; use it as a context
    manager or call :meth:`close`. What is on disk is the truth: :meth:`results` reads it
    back (a stop can land between a record's write and anything after it).

    Attributes:
        path: The journal file.
    """

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self._fd = fd

    @classmethod
    def start(cls, path: Path, identity: RunIdentity) -> JournalWriter:
        """Create (or empty) the journal and write its header.

        Raises:
            JournalError: Another run holds the journal.
            JournalWriteError: The file cannot be written.
        """
        writer = cls(path, _open_locked(path))
        try:
            os.ftruncate(writer._fd, 0)
            header = {"format": FORMAT, "version": VERSION, **identity.to_json()}
            writer._write(_dumps(header, sort_keys=False) + "\n")
        except BaseException:
            writer.close()
            raise
        return writer

    @classmethod
    def resume(cls, path: Path, identity: RunIdentity) -> tuple[JournalWriter, tuple[TrialResult, ...]]:
        """Open an existing journal of the same run to append to; return it and its trials.

        Raises:
            JournalError: Another run holds it, it is corrupt, or its identity differs
                (the message says how).
        """
        writer = cls(path, _open_locked(path))
        try:
            contents = read_journal(path)
            why = contents.identity.difference(identity)
            if why is not None:
                raise JournalError(f"cannot resume {path.parent}: {why}; pass --force to start again")
            os.ftruncate(writer._fd, contents.good_bytes)
        except BaseException:
            writer.close()
            raise
        return writer, contents.results

    def append(self, result: TrialResult) -> None:
        """Write one finished trial durably (flushed and fsynced).

        Raises:
            JournalWriteError: The record cannot be encoded or written.
        """
        record = {"index": result.index, "rows": list(result.rows), "extra": result.extra,
                  "wall_s": result.wall_s}
        try:
            line = _dumps(record, sort_keys=False)
        except (TypeError, ValueError) as exc:
            msg = f"trial {result.index}: its rows or extra data are not JSON values ({exc})"
            raise JournalWriteError(msg) from None
        self._write(line + "\n")

    def results(self) -> tuple[TrialResult, ...]:
        """Every finished trial in the journal, by index, as read back from disk.

        Raises:
            JournalError: The file became unreadable.
        """
        return read_journal(self.path).results

    def close(self) -> None:
        """Release the lock and close the file (idempotent)."""
        if self._fd >= 0:
            with contextlib.suppress(OSError):
                os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> JournalWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _write(self, text: str) -> None:
        data = text.encode("utf-8")
        try:
            os.lseek(self._fd, 0, os.SEEK_END)
            while data:
                data = data[os.write(self._fd, data):]
            os.fsync(self._fd)
        except OSError as exc:
            raise JournalWriteError(f"{self.path}: cannot write the journal: {exc.strerror or exc}") from None


def _open_locked(path: Path) -> int:
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise JournalWriteError(f"{path}: cannot open the journal: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise JournalError(f"{path.parent} is in use by another eval run (its journal is locked)") from None
    return fd


def _header(path: Path, line: bytes) -> RunIdentity:
    try:
        obj = json.loads(line)
        if not isinstance(obj, dict) or obj.get("format") != FORMAT:
            raise ValueError("not a tamp-wipe eval journal")
        if obj.get("version") != VERSION:
            raise ValueError(f"journal version {obj.get('version')!r}, this tamp-wipe reads {VERSION}")
        return RunIdentity.from_json(obj)
    except (ValueError, TypeError, KeyError) as exc:
        raise JournalError(f"{path}: line 1 is not a journal header ({exc})") from None


def _decode_record(line: bytes, tasks: int) -> TrialResult:
    obj = json.loads(line)
    index = _int(obj["index"])
    if not 0 <= index < tasks:
        raise ValueError(f"trial index {index} outside 0..{tasks - 1}")
    rows, extra, wall = obj["rows"], obj["extra"], obj["wall_s"]
    if not (isinstance(rows, list) and all(isinstance(r, dict) for r in rows) and isinstance(extra, dict)):
        raise TypeError("rows must be a list of objects and extra an object")
    if isinstance(wall, bool) or not isinstance(wall, (int, float)):
        raise TypeError("wall_s must be a number")
    return TrialResult(index, tuple(rows), extra, float(wall))


def _int(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise TypeError(f"expected an integer, got {v!r}")
    return v


def _plain(obj: Any) -> Any:
    """``json.dumps``'s ``default``: numpy values, paths and sets as JSON values."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, (set, frozenset)):
        return sorted(obj)
    raise TypeError(f"{type(obj).__name__} is not a JSON value")


def _dumps(obj: Any, *, sort_keys: bool) -> str:
    """Compact JSON on one line; NaN and infinities kept (Python's JSON reads them back)."""
    return json.dumps(obj, default=_plain, allow_nan=True, sort_keys=sort_keys, separators=(",", ":"),
                      ensure_ascii=False)
