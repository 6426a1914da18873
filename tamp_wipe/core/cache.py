"""Where derived robot data (reach maps, self-collision pairs) is kept on disk."""

from __future__ import annotations

import os
from pathlib import Path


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
