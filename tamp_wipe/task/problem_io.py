"""Read and write wipe problems: PDDL (geometry as static numeric fluents) <-> Scene.

Reading goes through our own PDDL reader (:mod:`tamp_wipe.task.pddl`,
:mod:`tamp_wipe.task.pddl_problem`): milliseconds for thousands of dirt, and one line
``file:line:column: what is wrong`` for any defect. The goal decides what is planned: the
dirt it asks to clean (``(not (dirty d))``) that is dirty in ``:init``; every other dirt is
*left*, with the reason (:class:`LeftDirt`), and the goal's other literals (``(arm-at
table)``, ...) are planned as they are.
"""

from __future__ import annotations

import logging
import math
import os
import re
import stat
from dataclasses import dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core.errors import InvalidArgument, InvalidProblem, InvalidScene
from tamp_wipe.core.scene import TABLE, Basin, DirtPatch, Plate, Scene, Sponge, Table
from tamp_wipe.task.pddl import TOTAL_COST, Domain, Fact, Literal, read_domain
from tamp_wipe.task.pddl_problem import Problem, domain_name_of, read_problem
from tamp_wipe.task.sexpr import SList, Source, parse_sexpr

_log = logging.getLogger(__name__)

DEFAULT_DOMAIN = DOMAINS_DIR / "wipe" / "domain.pddl"
"""The built-in wipe domain."""

GEOMETRY_FLUENTS = ("x", "y", "radius", "stubbornness", "height", "mass", "length", "width",
                    "sponge-capacity")
"""Static numeric fluents that carry geometry and physics, never written by the planner."""

TABLE_FLUENTS = ("x", "y", "length", "width", "height")
"""The table's optional geometry: centre of its top (x, y), extent along x (length) and y
(width), height of its top [m]; each absent one keeps the default table's value."""

GEOMETRY_OF = {
    "dirt": (("x", "y", "radius"), ("stubbornness",)),
    "plate": (("x", "y"), ("radius", "height", "mass")),
    "basin": (("x", "y"), ()),
    "table": ((), TABLE_FLUENTS),
}
"""Object kind -> (required, optional) geometry fluents."""

MAX_FILE_BYTES = 64 * 1024 * 1024
"""Largest problem or domain file read [bytes] (a 5000-dirt problem is about 0.8 MB)."""

MAX_DIRT = 20_000
"""Most dirt objects in one problem (the planner is measured up to 5000)."""

MAX_PLATES = 64
"""Most plates in one problem (each is a location of the task: its travel costs grow with
the square of their count)."""

MAX_BASINS = 8
"""Most basins in one problem."""

PDDL_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")
"""A name PDDL reads back (it is read case-insensitively)."""


class LeftDirt(NamedTuple):
    """A dirt object of the problem the plan does not wipe, and why.

    Attributes:
        dirt: Its name.
        reason: ``NotInGoal`` (dirty, but the goal does not ask to clean it),
            ``CleanInInit`` (no ``(dirty d)`` in ``:init``: nothing to wipe) or
            ``GoalKeepsDirty`` (the goal asks ``(dirty d)``).
        message: One line saying so.
    """

    dirt: str
    reason: str
    message: str


@dataclass(frozen=True)
class LoadedProblem:
    """A problem file read into geometry and symbols.

    Attributes:
        scene: The geometric scene, validated: every dirt that is dirty in ``:init`` (the
            simulated truth), whether the goal asks to clean it or not.
        problem_path: Where it was read from.
        domain_path: The domain it was read with.
        name: The problem's name.
        goal_dirt: Names of the dirt the goal asks to clean and that is dirty, in scene order.
        domain_name: The domain's name.
        domain: The domain as read.
        pddl: The problem as read (objects, facts, numbers, goal literals).
        left: The dirt objects not planned for, with why.
        goal_literals: The goal's literals that are not about ``dirty`` (planned as they are).
        keep_dirty: Dirt the goal asks to stay dirty (``(dirty d)``).
    """

    scene: Scene
    problem_path: Path
    domain_path: Path
    name: str
    goal_dirt: tuple[str, ...]
    domain_name: str
    domain: Domain
    pddl: Problem
    left: tuple[LeftDirt, ...] = ()
    goal_literals: tuple[Literal, ...] = ()
    keep_dirty: tuple[str, ...] = ()

    @property
    def goal_scene(self) -> Scene:
        """The scene with the goal's dirt only (what a plan wipes)."""
        goal = set(self.goal_dirt)
        return replace(self.scene, dirt=tuple(d for d in self.scene.dirt if d.name in goal))


def _read_text(path: Path, what: str) -> str:
    """A file's text; refuses what is not a regular file (a FIFO would block) or too large.

    The file is opened without blocking and checked on its open descriptor (no window
    between the check and the read), and at most one byte more than the bound is read.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise InvalidProblem(f"{what} {path}: no such file") from None
    except IsADirectoryError:
        raise InvalidProblem(f"{what} {path}: is a directory, not a PDDL file") from None
    except OSError as exc:
        raise InvalidProblem(f"{what} {path}: cannot read ({exc.strerror})") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        if stat.S_ISDIR(st.st_mode):
            raise InvalidProblem(f"{what} {path}: is a directory, not a PDDL file")
        raise InvalidProblem(f"{what} {path}: not a regular file (a device, FIFO or socket)")
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(MAX_FILE_BYTES + 1)
        except OSError as exc:
            raise InvalidProblem(f"{what} {path}: cannot read ({exc.strerror})") from None
    if len(data) > MAX_FILE_BYTES:
        raise InvalidProblem(f"{what} {path}: more than the {MAX_FILE_BYTES} bytes a problem may have")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidProblem(f"{what} {path}: not UTF-8 text (byte {exc.start})") from None


def _shipped_domains() -> dict[str, Path]:
    """Domain name -> file, for the domains shipped under ``domains/``."""
    out: dict[str, Path] = {}
    for path in sorted(DOMAINS_DIR.glob("*/domain.pddl")):
        m = re.search(r"\(\s*domain\s+([^\s()]+)", path.read_text(encoding="utf-8"), re.IGNORECASE)
        if m:
            out[m[1].lower()] = path
    return out


def shipped_domain(source: Source, top: SList) -> Path:
    """The shipped domain file whose name the problem's ``(:domain ...)`` gives.

    Args:
        source: The problem's file and text.
        top: Its parsed text.

    Raises:
        InvalidProblem: The problem names no domain, or one that is not shipped (pass
            ``--domain``).
    """
    src = source
    wanted, pos = domain_name_of(src, top)
    shipped = _shipped_domains()
    if wanted is None:
        raise src.error(pos, "the problem has no (:domain NAME)")
    if wanted not in shipped:
        names = ", ".join(shipped)
        raise src.error(pos, f"domain {wanted!r} is not shipped (shipped: {names}); "
                        "give its file with --domain")
    return shipped[wanted]


def load_problem(problem_path: Path | str, domain_path: Path | str | None = None) -> LoadedProblem:
    """Parse a wipe problem into a Scene and the symbolic problem.

    Args:
        problem_path: The PDDL problem file.
        domain_path: The PDDL domain (default: the shipped domain the problem names).

    Returns:
        The loaded problem.

    Raises:
        InvalidProblem: Unreadable or malformed PDDL, unknown objects, missing geometry
            (``file:line:column: ...``; a defect of the domain names the domain file).
        InvalidScene: Geometry that cannot be (dirt off the table, negative radius, ...).
    """
    problem_path = Path(problem_path)
    return parse_problem(_read_text(problem_path, "problem"), problem_path, domain_path)


def parse_problem(
    text: str, problem_path: Path | str, domain_path: Path | str | None = None, *,
    domain: Domain | None = None,
) -> LoadedProblem:
    """Parse a wipe problem's PDDL text (what :func:`load_problem` does once it has read the file).

    Args:
        text: The problem's PDDL.
        problem_path: The name messages and :attr:`LoadedProblem.problem_path` give it.
        domain_path: The PDDL domain (default: the shipped domain the problem names).
        domain: The domain, already read (``domain_path`` is then ignored; a problem from
            unified-planning, :mod:`tamp_wipe.task.up_bridge`, brings its own).

    Raises:
        InvalidProblem, InvalidScene: As :func:`load_problem`.
    """
    problem_path = Path(problem_path)
    source = Source(problem_path, text)
    top = parse_sexpr(source)
    if domain is not None:
        domain_path = domain.source.path
    else:
        domain_path = Path(domain_path) if domain_path is not None else shipped_domain(source, top)
        domain = read_domain(Source(domain_path, _read_text(domain_path, "domain")))
    pb = read_problem(source, domain, top)
    try:
        scene, goal_dirt, left, keep = _scene_from_pddl(pb, domain)
    except InvalidScene as exc:
        raise InvalidScene(f"{problem_path}: {exc}") from None
    goal_literals = tuple(g for g in pb.goal if g[1][0] != "dirty")
    _log.info("%s: problem %s of domain %s (%s): %d dirt, %d plate(s), %d to clean", problem_path,
              pb.name, domain.name, domain_path, len(scene.dirt), len(scene.plates), len(goal_dirt))
    return LoadedProblem(
        scene=scene,
        problem_path=problem_path,
        domain_path=domain_path,
        name=pb.name,
        goal_dirt=goal_dirt,
        domain_name=domain.name,
        domain=domain,
        pddl=pb,
        left=left,
        goal_literals=goal_literals,
        keep_dirty=keep,
    )


def _kind(pb: Problem, domain: Domain, name: str) -> str | None:
    """``dirt``, ``plate``, ``basin``, ``table`` or None (an object without geometry)."""
    t = pb.objects.get(name) or domain.constants.get(name)
    if t is None:
        return None
    if domain.is_subtype(t, "dirt"):
        return "dirt"
    if domain.is_subtype(t, "surface"):
        return "table" if name == TABLE else "plate"
    if "basin" in domain.types and domain.is_subtype(t, "basin"):
        return "basin"
    return None


def _geometry(pb: Problem, domain: Domain) -> dict[Fact, float]:
    """The geometry fluents of ``:init``, each checked to apply to its object.

    Raises:
        InvalidProblem: A geometry fluent of an object it means nothing for (the table's
            radius), or a number no one reads.
    """
    costs = domain.cost_functions()
    out: dict[Fact, float] = {}
    for key, value in pb.numbers.items():
        f = key[0]
        if f in costs or f == TOTAL_COST:
            continue  # costs: checked against the operators' by the planner
        if f not in GEOMETRY_FLUENTS:
            raise pb.error_at(key, f"({' '.join(key)}): {f} is neither geometry nor an action cost; "
                              "nothing reads it")
        if f == "sponge-capacity":
            out[key] = value
            continue
        kind = _kind(pb, domain, key[1]) if len(key) == 2 else None
        required, optional = GEOMETRY_OF.get(kind or "", ((), ()))
        if f not in required + optional:
            what = f"a {kind} has no {f}" if kind else f"{key[1]} has no geometry"
            users = ", ".join(k for k, (r, o) in GEOMETRY_OF.items() if f in r + o) or "nothing"
            raise pb.error_at(key, f"({' '.join(key)}): {what} ({f} applies to: {users})")
        out[key] = value
    return out


def _scene_from_pddl(
    pb: Problem, domain: Domain
) -> tuple[Scene, tuple[str, ...], tuple[LeftDirt, ...], tuple[str, ...]]:
    """The Scene, the goal's dirt, the dirt left and the dirt the goal keeps dirty."""
    if "surface" not in domain.types or "dirt" not in domain.types:
        raise domain.source.error(0, "a wipe domain declares the types 'surface' and 'dirt'")
    kinds = {o: _kind(pb, domain, o) for o in pb.objects}
    if TABLE not in kinds or kinds[TABLE] != "table":
        raise pb.source.error(0, "the problem has no 'table - surface' object")
    dirts = [o for o, k in kinds.items() if k == "dirt"]
    for kind, most in (("dirt", MAX_DIRT), ("plate", MAX_PLATES), ("basin", MAX_BASINS)):
        named = [o for o, k in kinds.items() if k == kind]
        if len(named) > most:
            raise pb.error_at(named[most], f"{len(named)} {kind} objects, more than the {most} "
                              "a problem may have")
    numbers = _geometry(pb, domain)
    on: dict[str, list[str]] = {}
    dirty: set[str] = set()
    for fact in pb.facts:
        if fact[0] == "on" and len(fact) == 3:
            on.setdefault(fact[1], []).append(fact[2])
        elif fact[0] == "dirty" and len(fact) == 2:
            dirty.add(fact[1])

    def need(fluent: str, name: str) -> float:
        if (fluent, name) not in numbers:
            raise pb.error_at(name, f"missing (= ({fluent} {name}) ...) in :init")
        return numbers[(fluent, name)]

    plates = []
    for name, plate_kind in kinds.items():
        if plate_kind != "plate":
            continue
        kwargs: dict[str, float] = {}
        for fluent, field_name in (("radius", "radius_m"), ("height", "height_m"), ("mass", "mass_kg")):
            if (fluent, name) in numbers:
                kwargs[field_name] = numbers[(fluent, name)]
        plates.append(Plate(name=name, x_m=need("x", name), y_m=need("y", name), **kwargs))
    patches = []
    for name in dirts:
        where = on.get(name, [])
        if len(where) != 1:
            raise pb.error_at(name, f"dirt {name} must be (on {name} SURFACE) exactly once, "
                              f"found {len(where)}")
        patches.append(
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
        Basin(name=n, x_m=need("x", n), y_m=need("y", n)) for n, k in kinds.items() if k == "basin"
    )
    sponge = Sponge(capacity=numbers.get(("sponge-capacity",), math.inf))
    table = _table(numbers)
    start, end = table.wipe_ends_xy()
    world = {"table": table, "basins": basins, "sponge": sponge, "wipe_start_xy": start, "wipe_end_xy": end}
    # Every declared dirt is checked where it is; only the dirty ones are dirt in the world.
    Scene(plates=tuple(plates), dirt=tuple(patches), **world)  # type: ignore[arg-type]
    scene = Scene(plates=tuple(plates), dirt=tuple(d for d in patches if d.name in dirty),
                  **world)  # type: ignore[arg-type]
    return (scene, *_goal_dirt(pb, dirts, dirty))


def _table(numbers: dict[Fact, float]) -> Table:
    """The table of the problem's table fluents (:data:`TABLE_FLUENTS`), the default where absent."""
    d = Table()
    given = [numbers.get((f, TABLE)) for f in TABLE_FLUENTS]
    if all(v is None for v in given):
        return d
    x, y, length, width, top = (
        v if v is not None else default
        for v, default in zip(given, (*d.center_m[:2], *d.size_m[:2], d.top_z_m), strict=True)
    )
    return Table.from_top(x, y, length, width, top)


def _goal_dirt(
    pb: Problem, dirts: list[str], dirty: set[str]
) -> tuple[tuple[str, ...], tuple[LeftDirt, ...], tuple[str, ...]]:
    """(goal dirt that is dirty, dirt left with why, dirt the goal keeps dirty), in problem order."""
    clean_goal = {g[1][1] for g in pb.goal if g[1][0] == "dirty" and not g[0]}
    keep = {g[1][1] for g in pb.goal if g[1][0] == "dirty" and g[0]}
    for name in clean_goal & keep:
        raise pb.error_at((True, ("dirty", name)),
                          f"the goal asks both (dirty {name}) and (not (dirty {name}))")
    left: list[LeftDirt] = []
    for name in dirts:
        if name not in dirty:
            left.append(LeftDirt(name, "CleanInInit",
                                 f"{name} is not (dirty {name}) in :init: nothing to wipe"))
        elif name in keep:
            left.append(LeftDirt(name, "GoalKeepsDirty", f"the goal asks (dirty {name})"))
        elif name not in clean_goal:
            left.append(LeftDirt(name, "NotInGoal", f"{name} is dirty but the goal does not ask to clean it"))
    goal = tuple(n for n in dirts if n in dirty and n in clean_goal)
    return goal, tuple(left), tuple(n for n in dirts if n in keep and n in dirty)


def _fmt(v: float) -> str:
    """Shortest positional decimal that reads back to the same float (PDDL has no exponent)."""
    return np.format_float_positional(v, unique=True, trim="-")


def check_pddl_name(name: str, what: str = "name") -> str:
    """``name`` if PDDL reads it back as one name, else InvalidArgument saying what is wrong."""
    if not PDDL_NAME.fullmatch(name):
        raise InvalidArgument(f"{what} {name!r}: a PDDL name is a letter, then letters, digits, '-' or '_'")
    return name


def problem_to_pddl(scene: Scene, name: str = "wipe-problem", *, domain: str = "wipe") -> str:
    """Write a Scene as a PDDL problem in ARCHITECTURE.md's format (goal: every dirt clean).

    Raises:
        InvalidArgument: A name (problem, domain, object) that PDDL would not read back.
    """
    check_pddl_name(name, "problem name")
    check_pddl_name(domain, "domain name")
    for obj in (*scene.surfaces, *(d.name for d in scene.dirt), *(b.name for b in scene.basins)):
        check_pddl_name(obj, "object name")
    surfaces = " ".join(scene.surfaces)
    dirt_names = " ".join(d.name for d in scene.dirt)
    lines = [f"(define (problem {name})", f"  (:domain {domain})"]
    objs = f"  (:objects {surfaces} - surface" + (f" {dirt_names} - dirt" if scene.dirt else "")
    if scene.basins:
        objs += " " + " ".join(b.name for b in scene.basins) + " - basin"
    lines.append(objs + ")")
    lines.append("  (:init")
    if scene.table != Table():
        t = scene.table
        lines.append(f"    (= (x table) {_fmt(t.center_m[0])}) (= (y table) {_fmt(t.center_m[1])})"
                     f" (= (length table) {_fmt(t.size_m[0])}) (= (width table) {_fmt(t.size_m[1])})"
                     f" (= (height table) {_fmt(t.top_z_m)})")
    for b in scene.basins:
        lines.append(f"    (= (x {b.name}) {_fmt(b.x_m)}) (= (y {b.name}) {_fmt(b.y_m)})")
    if math.isfinite(scene.sponge.capacity):
        lines.append(f"    (= (sponge-capacity) {_fmt(scene.sponge.capacity)})")
    for p in scene.plates:
        line = (f"    (= (x {p.name}) {_fmt(p.x_m)}) (= (y {p.name}) {_fmt(p.y_m)})"
                f" (= (radius {p.name}) {_fmt(p.radius_m)})")
        default = Plate(p.name, p.x_m, p.y_m)
        if p.height_m != default.height_m:
            line += f" (= (height {p.name}) {_fmt(p.height_m)})"
        if p.mass_kg != default.mass_kg:
            line += f" (= (mass {p.name}) {_fmt(p.mass_kg)})"
        lines.append(line)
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
