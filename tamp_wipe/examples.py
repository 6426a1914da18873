"""The problems shipped with the package, by name: ``DOMAIN:NAME`` (e.g. ``wipe:fig3_five_dirt``).

They live in the package (``tamp_wipe/domains/<domain>/problems/<name>.pddl``, installed
with the wheel), so a name works from a plain ``pip install`` as from a checkout.
:func:`resolve` turns a name into the file; :func:`examples` lists them; :func:`copy_examples`
copies them out (with their domains) for editing, never replacing a file.
"""

from __future__ import annotations

import logging
import os
import re
import tempfile
from pathlib import Path
from typing import NamedTuple

from tamp_wipe.core.errors import InvalidArgument

_log = logging.getLogger(__name__)

DOMAINS_DIR = Path(__file__).resolve().parent / "domains"
"""The shipped domains: one folder each, with ``domain.pddl`` and ``problems/*.pddl``."""

REF = re.compile(r"(?P<domain>[A-Za-z][A-Za-z0-9_-]*):(?P<name>[A-Za-z0-9][A-Za-z0-9_.-]*)")
"""What a shipped problem's name looks like: ``DOMAIN:NAME`` (NAME with or without ``.pddl``)."""


class Example(NamedTuple):
    """One shipped problem.

    Attributes:
        ref: Its name, ``DOMAIN:NAME`` (the domain's folder, the file's stem).
        path: The problem file.
        domain_path: The domain file beside it.
    """

    ref: str
    path: Path
    domain_path: Path


def examples() -> tuple[Example, ...]:
    """Every shipped problem, sorted by name."""
    out = []
    for domain in sorted(DOMAINS_DIR.glob("*/domain.pddl")):
        for problem in sorted((domain.parent / "problems").glob("*.pddl")):
            out.append(Example(f"{domain.parent.name}:{problem.stem}", problem, domain))
    return tuple(out)


def is_ref(text: str | os.PathLike[str]) -> bool:
    """Whether ``text`` is written as a shipped problem's name (``DOMAIN:NAME``), not a path."""
    return isinstance(text, str) and REF.fullmatch(text) is not None


def resolve(ref: str | os.PathLike[str]) -> Path:
    """The file of a problem given by name (``DOMAIN:NAME``) or by path.

    An existing file is returned as it is, also one whose name has a colon; a
    ``DOMAIN:NAME`` is looked up among the shipped problems (``-`` and ``_`` alike, case
    ignored, ``.pddl`` optional); anything else is returned as a path for the reader to
    judge.

    Args:
        ref: ``DOMAIN:NAME`` or a path.

    Returns:
        The problem file.

    Raises:
        InvalidArgument: A ``DOMAIN:NAME`` that names no shipped problem (the message lists
            the shipped ones).
    """
    path = Path(ref)
    if not is_ref(ref) or path.exists():
        return path
    m = REF.fullmatch(str(ref))
    assert m is not None  # is_ref
    name = m["name"][:-5] if m["name"].lower().endswith(".pddl") else m["name"]
    key = _key(m["domain"], name)
    for ex in examples():
        if _key(*ex.ref.split(":")) == key:
            _log.debug("%s is the shipped problem %s", ref, ex.path)
            return ex.path
    shipped = ", ".join(ex.ref for ex in examples())
    raise InvalidArgument(f"{ref}: no shipped problem of that name (shipped: {shipped})")


def _key(domain: str, name: str) -> tuple[str, str]:
    return domain.lower().replace("-", "_"), name.lower().replace("-", "_")


def select(refs: list[str] | tuple[str, ...] = ()) -> tuple[Example, ...]:
    """The shipped problems named by ``refs`` (all of them for none), in the order given.

    Raises:
        InvalidArgument: A name that is not a shipped problem's.
    """
    if not refs:
        return examples()
    by_path = {ex.path: ex for ex in examples()}
    out = []
    for ref in refs:
        path = resolve(ref) if is_ref(ref) else None
        if path is None or path not in by_path:
            shipped = ", ".join(ex.ref for ex in examples())
            raise InvalidArgument(f"{ref}: not a shipped problem (shipped: {shipped})")
        out.append(by_path[path])
    return tuple(out)


def copy_examples(folder: str | os.PathLike[str], refs: list[str] | tuple[str, ...] = ()) -> list[Path]:
    """Copy shipped problems and their domains into ``folder``, never replacing a file.

    The layout is the package's: ``folder/<domain>/domain.pddl`` and
    ``folder/<domain>/problems/<name>.pddl``. Every target is checked first: if one exists,
    nothing is copied. A domain file that exists with the same content is left as it is (so
    copying one problem, then another, works).

    Args:
        folder: Where to copy to (created if missing).
        refs: Which problems (``DOMAIN:NAME``); all of them for none.

    Returns:
        The files written.

    Raises:
        InvalidArgument: An unknown name, ``folder`` is a file, or a target file exists.
    """
    root = Path(folder)
    chosen = select(refs)
    if root.exists() and not root.is_dir():
        raise InvalidArgument(f"{root}: exists and is not a folder")
    plan: dict[Path, Path] = {}
    for ex in chosen:
        domain = ex.path.parent.parent.name
        plan[root / domain / "problems" / ex.path.name] = ex.path
        plan[root / domain / "domain.pddl"] = ex.domain_path
    for target, source in plan.items():
        if target.is_symlink() or target.exists():
            if target.name == "domain.pddl" and target.is_file() and _same_bytes(target, source):
                continue
            raise InvalidArgument(f"{target} exists; not overwriting it (choose another folder)")
    written = []
    for target, source in plan.items():
        if target.exists() and target.name == "domain.pddl":
            continue
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            _copy_new(source, target)
        except FileExistsError:
            raise InvalidArgument(f"{target} exists; not overwriting it (choose another folder)") from None
        except OSError as exc:
            raise InvalidArgument(f"{target}: cannot write ({exc.strerror})") from None
        written.append(target)
    return written


def _same_bytes(a: Path, b: Path) -> bool:
    try:
        return a.read_bytes() == b.read_bytes()
    except OSError:
        return False


def _copy_new(source: Path, target: Path) -> None:
    """Write ``source``'s bytes to a new file ``target``, whole or not at all, never replacing one.

    Raises:
        FileExistsError: ``target`` exists (also when created meanwhile).
        OSError: It cannot be written.
    """
    data = source.read_bytes()
    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=".partial", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        try:
            os.link(tmp, target)  # atomic; fails if target exists
        except FileExistsError:
            raise
        except OSError:  # no hard links here: exclusive create
            with open(target, "xb") as f:
                f.write(data)
    finally:
        os.unlink(tmp)
