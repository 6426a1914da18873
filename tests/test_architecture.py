"""The package's layers, read from its source: who may import whom, no cycles, small files."""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "tamp_wipe"

LOWER = ("core", "robots", "control", "motion", "wipepath", "perception", "task")
"""Layers that work on arrays and dataclasses, testable without a simulator."""

UPPER = ("sim", "skills", "loop", "operators", "commands", "experiments")
"""Layers the lower ones may not import, not even lazily or for type checking."""

MAX_LINES = 600


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _resolve(name: str) -> str | None:
    """The project module an import names (a package's ``__init__`` for a package)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports(module: str) -> Iterator[tuple[str, int]]:
    """(imported project module, line) for every import statement in ``module``."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            names = [f"{base}.{a.name}" for a in node.names] + [base]
        else:
            continue
        for n in names:
            if n.split(".")[0] == "tamp_wipe":
                target = _resolve(n)
                if target is not None and target != module:
                    yield target, node.lineno


def _third_party(module: str) -> set[str]:
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            out.add(node.module.split(".")[0])
    return out - {"tamp_wipe", "__future__"} - set(sys.stdlib_module_names)


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize("layer", LOWER)
def test_lower_layers_do_not_import_upper_ones(layer: str) -> None:
    """The lower layers (core, robots, control, motion, ...) import no simulator, skill or loop code."""
    bad = [
        f"{m}:{line} imports {t}"
        for m in MODULES
        if _layer(m) == layer
        for t, line in _imports(m)
        if _layer(t) in UPPER
    ]
    assert not bad, "\n".join(bad)


def test_core_imports_numpy_and_the_standard_library_only() -> None:
    """The bottom layer has no dependency beyond numpy (and other core modules)."""
    bad = {m: _third_party(m) - {"numpy"} for m in MODULES if _layer(m) == "core"}
    bad |= {
        m: {t for t, _ in _imports(m) if _layer(t) != "core"} for m in MODULES if _layer(m) == "core"
    }
    assert not {m: v for m, v in bad.items() if v}


def test_pybullet_is_imported_only_under_sim() -> None:
    """The simulator stays behind ``tamp_wipe.sim``."""
    bad = [m for m in MODULES if "pybullet" in _third_party(m) and _layer(m) != "sim"]
    assert not bad


def test_no_import_cycle_between_modules() -> None:
    """No chain of imports, lazy ones included, leads from a module back to itself."""
    graph = {m: sorted({t for t, _ in _imports(m)}) for m in MODULES}
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in graph[m]:
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t) :] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m)
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)


def test_no_python_file_over_600_lines() -> None:
    """Modules stay small enough to read in one sitting."""
    long = {
        str(p.relative_to(PACKAGE)): n
        for p in MODULES.values()
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert not long
