"""Read and write wipe problems: PDDL (geometry as static numeric fluents) <-> Scene.

Reading goes through unified-planning's PDDL reader (imported lazily: it costs about 1 s),
so the symbolic problem and the geometry come from one parse.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core.errors import InvalidProblem, InvalidScene
from tamp_wipe.core.scene import TABLE, Basin, DirtPatch, Plate, Scene, Sponge

DEFAULT_DOMAIN = DOMAINS_DIR / "wipe" / "domain.pddl"
"""The built-in wipe domain."""

GEOMETRY_FLUENTS = ("x", "y", "radius", "stubbornness", "height", "mass", "sponge-capacity")
"""Static numeric fluents that carry geometry and physics, never written by the planner."""


@dataclass(frozen=True)
class LoadedProblem:
    """A problem file read into geometry and symbols.

    Attributes:
        scene: The geometric scene, validated.
        up_problem: The unified-planning problem as parsed (geometry fluents included).
        problem_path: Where it was read from.
        domain_path: The domain it was read with.
        name: The problem's name.
        goal_dirt: Names of the dirt the goal asks to clean, in goal order.
        domain_name: The domain's name.
    """

    scene: Scene
    up_problem: Any
    problem_path: Path
    domain_path: Path
    name: str
    goal_dirt: tuple[str, ...]
    domain_name: str = "wipe"


def _domain_name(text: str) -> str | None:
    """The name in ``(:domain NAME)`` of a problem (or ``(domain NAME)`` of a domain)."""
    m = re.search(r"\(\s*:?domain\s+([^\s()]+)", text, flags=re.IGNORECASE)
    return m[1].lower() if m else None


def shipped_domain(problem_text: str) -> Path:
    """The shipped domain file whose name the problem's ``(:domain ...)`` gives.

    Falls back to the wipe domain when the problem names none or an unknown one (the
    reader then reports the mismatch).
    """
    wanted = _domain_name(problem_text)
    for path in sorted(DOMAINS_DIR.glob("*/domain.pddl")):
        if wanted is not None and _domain_name(path.read_text(encoding="utf-8")) == wanted:
            return path
    return DEFAULT_DOMAIN


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    m = re.match(r"Found invalid expression: (\S+)\. From line: (\d+), col (\d+)", text)
    if m:
        text = f"unknown object or symbol {m[1]!r} (line {m[2]}, column {m[3]})"
    return text if len(text) <= 300 else text[:297] + "..."


def _read_text(path: Path, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidProblem(f"{what} {path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidProblem(f"{what} {path}: cannot read ({_one_line(exc)})") from None


def load_problem(problem_path: Path | str, domain_path: Path | str | None = None) -> LoadedProblem:
    """Parse a wipe problem into a Scene and the symbolic problem.

    Args:
        problem_path: The PDDL problem file.
        domain_path: The PDDL domain (default: the shipped domain the problem names).

    Returns:
        The loaded problem.

    Raises:
        InvalidProblem: Unreadable or malformed PDDL, unknown objects, missing geometry.
        InvalidScene: Geometry that cannot be (dirt off the table, negative radius, ...).
    """
    problem_path = Path(problem_path)
    problem_text = _read_text(problem_path, "problem")
    domain_path = Path(domain_path) if domain_path is not None else shipped_domain(problem_text)
    domain_text = _read_text(domain_path, "domain")
    from unified_planning.io import PDDLReader

    try:
        up_problem = PDDLReader().parse_problem_string(domain_text, problem_text)
    except Exception as exc:  # the reader raises pyparsing and UP errors of many kinds
        raise InvalidProblem(f"{problem_path}: {_one_line(exc)}") from None
    try:
        scene, goal_dirt = _scene_from_up(up_problem)
    except InvalidScene as exc:
        raise InvalidScene(f"{problem_path}: {exc}") from None
    except InvalidProblem as exc:
        raise InvalidProblem(f"{problem_path}: {exc}") from None
    return LoadedProblem(
        scene=scene,
        up_problem=up_problem,
        problem_path=problem_path,
        domain_path=domain_path,
        name=up_problem.name,
        goal_dirt=goal_dirt,
        domain_name=_domain_name(domain_text) or "wipe",
    )


def _number(value: Any) -> float:
    """A UP constant as float (Fractions and ints included)."""
    c = value.constant_value()
    return float(Fraction(c)) if not isinstance(c, bool) else float(c)


def _scene_from_up(pb: Any) -> tuple[Scene, tuple[str, ...]]:
    """Extract the Scene and the goal's dirt from a parsed unified-planning problem."""
    objects_by_type: dict[str, list[str]] = {}
    for obj in pb.all_objects:
        objects_by_type.setdefault(obj.type.name, []).append(obj.name)
    surfaces = objects_by_type.get("surface", [])
    dirts = objects_by_type.get("dirt", [])
    if TABLE not in surfaces:
        raise InvalidProblem("the problem has no 'table - surface' object")
    numbers: dict[tuple[str, str], float] = {}
    on: dict[str, list[str]] = {}
    for fluent_exp, value in pb.explicit_initial_values.items():
        fname = fluent_exp.fluent().name
        args = [a.object().name for a in fluent_exp.args]
        if fname in GEOMETRY_FLUENTS and len(args) <= 1:
            v = _number(value)
            key = args[0] if args else ""
            if not math.isfinite(v):
                raise InvalidScene(f"({fname} {key}) is not finite".replace(" )", ")"))
            numbers[(fname, key)] = v
        elif fname == "on" and value.is_true():
            on.setdefault(args[0], []).append(args[1])

    def need(fluent: str, name: str) -> float:
        if (fluent, name) not in numbers:
            raise InvalidProblem(f"missing (= ({fluent} {name}) ...) in :init")
        return numbers[(fluent, name)]

    plates = []
    for name in surfaces:
        if name == TABLE:
            continue
        kwargs: dict[str, float] = {}
        for fluent, field_name in (("radius", "radius_m"), ("height", "height_m"), ("mass", "mass_kg")):
            if (fluent, name) in numbers:
                kwargs[field_name] = numbers[(fluent, name)]
        plates.append(Plate(name=name, x_m=need("x", name), y_m=need("y", name), **kwargs))
    dirt = []
    for name in dirts:
        where = on.get(name, [])
        if len(where) != 1:
            raise InvalidProblem(
                f"dirt {name} must be (on {name} SURFACE) exactly once, found {len(where)}"
            )
        dirt.append(
            DirtPatch(
                name=name,
                surface=where[0],
                x_m=need("x", name),
                y_m=need("y", name),
                radius_m=need("radius", name),
                stubbornness=numbers.get(("stubbornness", name), 1.0),
            )
        )
    basins = tuple(
        Basin(name=n, x_m=need("x", n), y_m=need("y", n)) for n in objects_by_type.get("basin", [])
    )
    sponge = Sponge(capacity=numbers.get(("sponge-capacity", ""), math.inf))
    scene = Scene(plates=tuple(plates), dirt=tuple(dirt), basins=basins, sponge=sponge)
    return scene, _goal_dirt(pb, set(dirts))


def _goal_dirt(pb: Any, dirt_names: set[str]) -> tuple[str, ...]:
    """Names of dirt d with ``(not (dirty d))`` in the goal."""
    found: list[str] = []

    def walk(e: Any) -> None:
        if e.is_and():
            for a in e.args:
                walk(a)
        elif e.is_not() and e.arg(0).is_fluent_exp() and e.arg(0).fluent().name == "dirty":
            found.append(e.arg(0).args[0].object().name)

    for g in pb.goals:
        walk(g)
    return tuple(n for n in found if n in dirt_names)


def _fmt(v: float) -> str:
    """Shortest positional decimal that reads back to the same float (PDDL has no exponent)."""
    return np.format_float_positional(v, unique=True, trim="-")


def problem_to_pddl(scene: Scene, name: str = "wipe-problem", *, domain: str = "wipe") -> str:
    """Write a Scene as a PDDL problem in ARCHITECTURE.md's format (goal: every dirt clean)."""
    surfaces = " ".join(scene.surfaces)
    dirt_names = " ".join(d.name for d in scene.dirt)
    lines = [f"(define (problem {name})", f"  (:domain {domain})"]
    objs = f"  (:objects {surfaces} - surface" + (f" {dirt_names} - dirt" if scene.dirt else "")
    if scene.basins:
        objs += " " + " ".join(b.name for b in scene.basins) + " - basin"
    lines.append(objs + ")")
    lines.append("  (:init")
    for b in scene.basins:
        lines.append(f"    (= (x {b.name}) {_fmt(b.x_m)}) (= (y {b.name}) {_fmt(b.y_m)})")
    if math.isfinite(scene.sponge.capacity):
        lines.append(f"    (= (sponge-capacity) {_fmt(scene.sponge.capacity)})")
    for p in scene.plates:
        lines.append(
            f"    (= (x {p.name}) {_fmt(p.x_m)}) (= (y {p.name}) {_fmt(p.y_m)})"
            f" (= (radius {p.name}) {_fmt(p.radius_m)})"
        )
    for d in scene.dirt:
        line = (
            f"    (on {d.name} {d.surface}) (dirty {d.name}) (= (x {d.name}) {_fmt(d.x_m)})"
            f" (= (y {d.name}) {_fmt(d.y_m)}) (= (radius {d.name}) {_fmt(d.radius_m)})"
        )
        if d.stubbornness != 1.0:
            line += f" (= (stubbornness {d.name}) {_fmt(d.stubbornness)})"
        lines.append(line)
    lines.append("  )")
    goal = " ".join(f"(not (dirty {d.name}))" for d in scene.dirt)
    lines.append(f"  (:goal (and {goal}))" if scene.dirt else "  (:goal (and))")
    lines.append(")")
    return "\n".join(lines) + "\n"
