"""tamp-wipe: task-and-motion planning for robotic surface wiping.

The public API (:mod:`tamp_wipe.api`, loaded on first use so that ``import tamp_wipe``
stays cheap)::

    import tamp_wipe

    report = tamp_wipe.solve("wipe:fig3_five_dirt")  # a SolveReport
    print(report.dirt_removed_pct)

:func:`load_problem`, :func:`solve`, :func:`plan`, :func:`wipe_path`, :func:`render`,
:func:`detect`, :func:`random_scene`; every setting in one :class:`SolveConfig` (the CLI's
defaults), read from TOML with :func:`load_settings`; the report :class:`SolveReport`
(``to_json()``: ``tamp-wipe solve --json``'s object). docs/API.md has the details.
``__init__.pyi`` gives type checkers the same names.
"""

from __future__ import annotations

import importlib
import logging
from pathlib import Path
from typing import Any

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())  # the application decides what shows

PACKAGE_DIR = Path(__file__).resolve().parent
ASSETS_DIR = PACKAGE_DIR / "assets"
DOMAINS_DIR = PACKAGE_DIR / "domains"

_API = (
    "SCHEMA_VERSION",
    "CameraConfig",
    "PlanReport",
    "ProblemLike",
    "Settings",
    "SolveConfig",
    "SolveReport",
    "detect",
    "load_problem",
    "load_settings",
    "plan",
    "random_scene",
    "render",
    "settings_toml",
    "solve",
    "wipe_path",
)

__all__ = ["ASSETS_DIR", "DOMAINS_DIR", "PACKAGE_DIR", "__version__", *_API]

def __getattr__(name: str) -> Any:
    """The public API's names, imported from :mod:`tamp_wipe.api` on first use (PEP 562)."""
    if name in _API:
        value = getattr(importlib.import_module("tamp_wipe.api"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'tamp_wipe' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
