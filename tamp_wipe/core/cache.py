"""Where derived robot data (reach maps, self-collision pairs) is kept on disk."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO


def cache_dir() -> Path | None:
    """The disk cache's folder (None: no disk cache).

    ``$TAMP_WIPE_CACHE_DIR`` (empty: no disk cache), else ``$XDG_CACHE_HOME/tamp-wipe``
    (``~/.cache/tamp-wipe``).
    """
    env = os.environ.get("TAMP_WIPE_CACHE_DIR")
    if env is not None:
        return Path(env) if env else None
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "tamp-wipe"


def write_cached(path: Path, write: Callable[[IO[bytes]], object]) -> None:
    """Write a cache file atomically: ``write(fh)`` into a temporary file beside ``path``, renamed.

    A reader never sees a half-written file; an unwritable cache is skipped (no error).
    """
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=path.suffix, dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                write(fh)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        pass
