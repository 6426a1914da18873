"""Fuzz the tamp-wipe CLI with malformed and adversarial problem files and argument sets.

Generates (seeded) mutations of the shipped problems (truncation, deleted or extra
parentheses, wrong types, unknown or duplicate objects, non-finite and huge numbers, dirt
off the table or on unknown surfaces, unreachable dirt, wrong domain names, requirements,
binary junk, empty files, enormous names, unicode, CRLF, special files, ...) plus bad
argument sets, runs ``tamp-wipe plan`` on every file (and ``paths``, ``render``,
``detect`` on a sample), each with a timeout, and checks the CLI contract:

- the exit status is 0, 1 or 2; a case marked ``reject`` must exit 2, one marked
  ``accept`` must not;
- exit 2 prints exactly one line on stderr, naming the file (or the option) and saying
  what is wrong;
- never a traceback (``Traceback`` or ``Exception ignored`` on stderr), never a hang.

Usage::

    python tests/fuzz/fuzz_problems.py --workdir /tmp/fuzz [--seed 0] [--mode driver|subprocess]
        [--jobs 2] [--sample N] [--timeout 60] [--report violations.json]

``subprocess`` runs each case as its own ``python -m tamp_wipe.cli`` process (faithful,
about 2 s a case); ``driver`` runs the cases in-process in a few long-lived driver
processes (fast; a driver that hangs or dies is replaced, the case reported). Exit
status 0 when every case holds the contract, 1 otherwise (each violation printed with
its exact input).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import re
import resource
import select
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "tamp_wipe" / "domains"
BASES = {p.stem: p for p in sorted((DOMAINS / "wipe" / "problems").glob("*.pddl"))}
BASES["four_dirt_rinse"] = DOMAINS / "wipe_rinse" / "problems" / "four_dirt_rinse.pddl"
MEMORY_LIMIT_BYTES = 3 << 30
"""Address-space limit of every CLI run (``/dev/zero`` as a problem must not eat the machine)."""

FLUENT = re.compile(r"\(=\s*\((?P<f>[\w-]+)\s+(?P<o>[\w-]+)\)\s*(?P<v>[-+0-9.eE]+)\s*\)")


@dataclass(frozen=True)
class Case:
    """One CLI run and what it must do.

    Attributes:
        name: Unique id (kind plus a number).
        kind: The mutation or argument class.
        argv: Arguments after ``tamp-wipe``.
        expect: ``reject`` (exit 2), ``accept`` (exit 0 or 1) or ``any`` (0, 1 or 2).
        names: A text an exit-2 line must contain (the file's name or the option); "" none.
        mentions: Texts the exit-2 line should also contain (the offending token); ``a|b``
            is satisfied by either.
        input: What the case feeds in, for the report (the mutation, or the file's head).
        timeout_s: Time allowed [s].
        stdout_closed: Run with stdout a pipe whose reader is gone (``| head -c 0``).
        then: A second command that must not exit 2 if the first exits 0 (read-back).
        heavy: Slow or hang-prone (left out of samples).
    """

    name: str
    kind: str
    argv: tuple[str, ...]
    expect: str = "any"
    names: str = ""
    mentions: tuple[str, ...] = ()
    input: str = ""
    timeout_s: float = 60.0
    stdout_closed: bool = False
    then: tuple[str, ...] = ()
    heavy: bool = False


@dataclass
class Outcome:
    """What a case did."""

    code: int | None
    stdout: str = ""
    stderr: str = ""
    wall_s: float = 0.0
    hung: bool = False
    then_code: int | None = None
    then_stderr: str = ""
    violations: list[str] = field(default_factory=list)


# ----------------------------------------------------------------------------- generation


class _Gen:
    """Writes case files into ``work`` and collects the cases."""

    def __init__(self, work: Path, seed: int) -> None:
        self.work = work
        self.rng = random.Random(seed)
        self.cases: list[Case] = []
        self.texts = {k: p.read_text(encoding="utf-8") for k, p in BASES.items()}
        work.mkdir(parents=True, exist_ok=True)

    def file(self, kind: str, data: str | bytes, suffix: str = ".pddl") -> Path:
        path = self.work / f"{kind}_{len(self.cases):03d}{suffix}"
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
        return path

    def problem(self, kind: str, data: str | bytes, expect: str, *, what: str, mentions: tuple[str, ...] = (),
                extra: tuple[str, ...] = (), heavy: bool = False) -> None:
        """A problem file case: ``plan`` on it (and ``paths``/``render``/``detect`` on 1 in 6)."""
        path = self.file(kind, data)
        head = data[:160] if isinstance(data, str) else repr(data[:80])
        info = f"{what}; file {path.name} starts {head!r}"
        commands = [("plan", *extra)]
        if self.rng.random() < 1 / 6:
            commands.append(self.rng.choice([("paths", "-f", "ordered"), ("render", "-o", str(path) + ".png"),
                                             ("detect",)]))
        for cmd, *rest in commands:
            self.add(Case(f"{kind}-{len(self.cases):03d}", kind, (cmd, str(path), *rest), expect, path.name,
                          mentions, info, heavy=heavy))

    def add(self, case: Case) -> None:
        self.cases.append(case)

    def base(self, *names: str) -> tuple[str, str]:
        key = self.rng.choice(names or tuple(self.texts))
        return key, self.texts[key]


def generate(work: Path, seed: int = 0) -> list[Case]:
    """Every case, its files written into ``work`` (deterministic for a seed)."""
    g = _Gen(work, seed)
    _syntax(g)
    _numbers(g)
    _geometry(g)
    _objects(g)
    _fluents_and_goals(g)
    _domains(g)
    _encodings(g)
    _special_paths(g)
    _arguments(g)
    return g.cases


def _syntax(g: _Gen) -> None:
    for key, text in g.texts.items():
        last = text.rindex(")")
        for _ in range(3):
            cut = g.rng.randrange(1, last)
            g.problem("truncated", text[:cut], "reject", what=f"{key}.pddl cut after {cut} characters")
        for kind, ch, op in (("drop-close", ")", "drop"), ("drop-open", "(", "drop"),
                             ("extra-close", ")", "insert"), ("extra-open", "(", "insert")):
            if op == "drop":
                i = g.rng.choice([m.start() for m in re.finditer(re.escape(ch), text)])
                g.problem(kind, text[:i] + text[i + 1:], "reject",
                          what=f"{key}.pddl without the {ch!r} at {i}")
            else:
                i = g.rng.randrange(1, last)
                g.problem(kind, text[:i] + ch + text[i:], "reject",
                          what=f"{key}.pddl with {ch!r} inserted at {i}")


def _set_fluent(text: str, fluent: str, obj: str | None, value: str) -> str:
    """``text`` with the first ``(= (fluent obj) v)`` (any object when None) set to ``value``."""
    for m in FLUENT.finditer(text):
        if m["f"] == fluent and (obj is None or m["o"] == obj):
            return text[:m.start("v")] + value + text[m.end("v"):]
    raise ValueError(f"no {fluent} fluent")


def _numbers(g: _Gen) -> None:
    values = ["1e400", "-1e400", "nan", "inf", "-inf", "1e308", "1e30", "-1e30", "0x10", "1,5", "1..5", "--1",
              "99999999999999999999999", "1e-320"]
    for v in values:
        for fluent in g.rng.sample(["x", "y", "radius"], 2):
            key, text = g.base()
            dirt = g.rng.choice([m["o"] for m in FLUENT.finditer(text)
                                 if m["f"] == fluent and m["o"][0] == "d"])
            expect = "any" if v == "1e-320" and fluent == "y" else "reject"
            g.problem("number", _set_fluent(text, fluent, dirt, v), expect,
                      what=f"{key}.pddl with ({fluent} {dirt}) = {v}", mentions=(f"{dirt}|{v}",))


def _geometry(g: _Gen) -> None:
    one, plate = g.texts["one_dirt"], g.texts["plate"]
    for fluent, v, why in (("x", "1.5", "dirt off the table (x)"), ("y", "0.9", "dirt off the table (y)"),
                           ("radius", "-0.02", "negative radius"), ("radius", "0", "zero radius"),
                           ("radius", "0.0002", "radius 0.2 mm"),
                           ("radius", "0.9", "dirt bigger than the table")):
        g.problem("geometry", _set_fluent(one, fluent, "d1", v), "reject", what=f"one_dirt.pddl: {why}",
                  mentions=("d1",))
    g.problem("geometry", _set_fluent(plate, "x", "d2", "0.9"), "reject", mentions=("d2",),
              what="plate.pddl: dirt d2 on plate1 placed off the plate")
    g.problem("geometry", _set_fluent(plate, "x", "plate1", "3"), "reject", mentions=("plate1",),
              what="plate.pddl: the plate off the table")
    g.problem("geometry", _set_fluent(plate, "radius", "plate1", "5"), "reject", mentions=("plate1",),
              what="plate.pddl: plate radius 5 m")
    g.problem("geometry", one.replace("(:init", "(:init (= (radius table) 5)"), "reject", mentions=("table",),
              what="one_dirt.pddl with (= (radius table) 5)")
    for v, expect in (("-1", "reject"), ("0", "reject"), ("1000000", "reject"), ("50", "any")):
        g.problem("stubbornness", one.replace("(:init", f"(:init (= (stubbornness d1) {v})"), expect,
                  what=f"one_dirt.pddl with stubbornness {v}", mentions=("d1",), heavy=v == "1000000")
    for x, y in ((1.0, 0.38), (1.04, -0.39), (0.27, 0.0)):
        text = _set_fluent(_set_fluent(one, "x", "d1", str(x)), "y", "d1", str(y))
        g.problem("unreachable", text, "any", what=f"one_dirt.pddl with d1 at the table's edge ({x}, {y})")
    five = g.texts["fig3_five_dirt"]
    g.problem("unreachable", _set_fluent(five, "x", "d3", "1.04"), "any",
              what="fig3_five_dirt.pddl with d3 out of reach at x = 1.04")


def _objects(g: _Gen) -> None:
    one, plate, rinse = g.texts["one_dirt"], g.texts["plate"], g.texts["four_dirt_rinse"]
    cases = [
        (one.replace("d1 - dirt", "d1 - basin"), "reject", ("basin",), "undeclared type basin for d1"),
        (one.replace("d1 - dirt", "d1 - surface"), "reject", ("d1",), "dirt d1 declared a surface"),
        (one.replace("table - surface", "table - dirt"), "reject", ("table",), "table declared a dirt"),
        (one.replace("(dirty d1)", "(dirty d1) (on d9 table)"), "reject", ("d9",),
         "unknown object d9 in :init"),
        (one.replace("(on d1 table)", "(on d1 floor)"), "reject", ("floor",), "d1 on unknown surface floor"),
        (one.replace("table - surface", "table floor - surface").replace("(on d1 table)", "(on d1 floor)"),
         "reject", ("floor",), "d1 on a declared surface floor without geometry"),
        (one.replace("d1 - dirt", "d1 d1 - dirt"), "reject", ("d1",), "duplicate object d1"),
        (one.replace("d1 - dirt", "d1 - dirt d1 - surface"), "reject", ("d1",),
         "d1 declared twice, two types"),
        (one.replace("table - surface", "table home - surface"), "reject", ("home",),
         "object home clashes with the domain constant"),
        (one.replace("d1", "1d"), "reject", ("1d",), "object name starting with a digit"),
        (one.replace("d1", "?d1"), "reject", ("?d1",), "object name starting with '?'"),
        (one.replace("d1", "d\u00e9"), "any", (), "unicode object name"),
        (one.replace("d1", "d\U0001f9fd"), "any", (), "emoji object name"),
        (one.replace("d1", "d" + "x" * 100_000), "any", (), "object name of 100001 characters"),
        (one.replace("(define (problem one-dirt)", "(define (problem " + "p" * 100_000 + ")"), "any", (),
         "problem name of 100000 characters"),
        (one.replace("table - surface ", ""), "reject", ("table",), "no table object"),
        (plate.replace("(on d2 plate1)", "(on d2 plate1) (on d2 table)"), "reject", ("d2",),
         "d2 on two surfaces"),
        (rinse.replace("basin1 - basin", "basin1 basin2 - basin"), "any", (), "a basin without geometry"),
    ]
    for text, expect, mentions, what in cases:
        g.problem("objects", text, expect, what=what, mentions=mentions)


def _fluents_and_goals(g: _Gen) -> None:
    one, five = g.texts["one_dirt"], g.texts["fig3_five_dirt"]
    cases = [
        (one.replace("(= (x d1) 0.6)", "(= (x d1) 0.6) (= (x d1) 0.7)"), "reject", ("d1",),
         "x of d1 assigned twice"),
        (one.replace("(= (x d1) 0.6)", ""), "reject", ("d1",), "x of d1 missing"),
        (one.replace("(= (radius d1) 0.02)", ""), "any", (), "radius of d1 missing"),
        (one.replace("(dirty d1)", "(dirty d1) (= (z d1) 0.5)"), "reject", ("z",), "unknown function z"),
        (one.replace("(= (x d1) 0.6)", "(= (x d1) table)"), "reject", ("d1",), "x of d1 is an object"),
        (one.replace("(= (x d1) 0.6)", "(= (x d1))"), "reject", (), "x of d1 without a value"),
        (one.replace("(on d1 table)", "(on table d1)"), "reject", ("table",),
         "on with its arguments swapped"),
        (one.replace("(dirty d1)", "(dirty d1) (dirty table)"), "reject", ("table",),
         "a surface declared dirty"),
        (one.replace("(dirty d1)", "(dirty d1) (sparkly d1)"), "reject", ("sparkly",), "unknown predicate"),
        (five.replace("(:goal (and (not (dirty d1)) ", "(:goal (and "), "any", (), "d1 left out of the goal"),
        (one.replace("(:goal (and (not (dirty d1))))", "(:goal (arm-at table))"), "any", (),
         "goal (arm-at table)"),
        (one.replace("(:goal (and (not (dirty d1))))", ""), "reject", ("goal",), "no goal"),
        (one.replace("(:goal (and (not (dirty d1))))", "(:goal (and (not (dirty d9))))"), "reject", ("d9",),
         "goal on an unknown object"),
        (one.replace("(:goal (and (not (dirty d1))))", "(:goal (dirty d1))"), "any", (), "goal: d1 dirty"),
        (one.replace("(:goal (and (not (dirty d1))))", "(:goal " + "(and " * 5000 + "(not (dirty d1))"
                     + ")" * 5001), "any", (), "goal nested 5000 levels deep"),
        (one.replace("(dirty d1)", ""), "any", (), "d1 not dirty in :init"),
    ]
    for text, expect, mentions, what in cases:
        g.problem("fluents-goals", text, expect, what=what, mentions=mentions)


def _domains(g: _Gen) -> None:
    one, plate = g.texts["one_dirt"], g.texts["plate"]
    for text, expect, mentions, what in (
        (one.replace("(:domain wipe)", "(:domain foo)"), "reject", ("foo",), "unknown domain foo"),
        (one.replace("(:domain wipe)", "(:domain wipe-rinse)"), "any", (), "wipe problem naming wipe-rinse"),
        (plate.replace("(:domain wipe)", "(:domain wipe) (:requirements :strips :typing)"), "any", (),
         "problem requirements the domain has"),
        (plate.replace("(:domain wipe)", "(:domain wipe) (:requirements :durative-actions)"), "reject",
         ("durative",), "problem requirement the domain lacks"),
        (plate.replace("(:domain wipe)", "(:domain wipe) (:requirements :made-up)"), "reject", ("made-up",),
         "unknown requirement"),
        (one.replace("(:domain wipe)", ""), "reject", ("domain",), "no :domain"),
    ):
        g.problem("domain", text, expect, what=what, mentions=mentions)


def _encodings(g: _Gen) -> None:
    one, plate = g.texts["one_dirt"], g.texts["plate"]
    cases: list[tuple[str | bytes, str, str]] = [
        ("", "reject", "empty file"),
        ("   \n\t\n", "reject", "whitespace only"),
        ("; only a comment\n", "reject", "comment only"),
        (one.replace("\n", "\r\n"), "accept", "CRLF line endings"),
        (one.replace("\n", "\r"), "any", "CR line endings"),
        (one.replace(" ", "\t"), "accept", "tabs for spaces"),
        (one.upper().replace("D1", "d1"), "accept", "upper-case keywords"),
        ("\ufeff" + one, "any", "UTF-8 byte-order mark"),
        (one.encode("utf-16"), "reject", "UTF-16 file"),
        (one.replace("d1", "d\udcff1").encode("utf-8", "surrogateescape"), "reject",
         "invalid UTF-8 in a name"),
        (one[:60] + "\0" + one[60:], "reject", "NUL byte inside"),
        (one + ";" + " " * 5_000_000 + "\n", "any", "5 MB comment after the problem"),
        (plate + "\n(define (problem second) (:domain wipe))", "reject", "a second problem after the first"),
        (one.replace("(:init", "(:init ; comment (on d1 plate9)\n"), "accept", "comment in :init"),
    ]
    for i in range(4):
        cases.append((random.Random(g.rng.random()).randbytes(g.rng.choice([16, 500, 4000])), "reject",
                      f"binary junk #{i}"))
    for data, expect, what in cases:
        g.problem("encoding", data, expect, what=what)


def _special_paths(g: _Gen) -> None:
    work, one = g.work, g.texts["one_dirt"]
    fifo = work / "fifo.pddl"
    with contextlib.suppress(FileExistsError):
        os.mkfifo(fifo)
    loop = work / "loop.pddl"
    with contextlib.suppress(FileExistsError):
        loop.symlink_to(loop)
    (work / "a dir.pddl").mkdir(exist_ok=True)
    spaced = work / "dirt wipe \u00e9.pddl"
    spaced.write_text(one, encoding="utf-8")
    junk_domain = g.file("junk-domain", "(define (domain wipe) (:predicates (on ?d)")
    for path, expect, heavy, what in (
        (work / "missing.pddl", "reject", False, "a file that does not exist"),
        (work / "a dir.pddl", "reject", False, "a directory"),
        (fifo, "reject", True, "a FIFO nobody writes to"),
        (Path("/dev/zero"), "reject", True, "/dev/zero (endless)"),
        (Path("/dev/null"), "reject", False, "/dev/null (empty)"),
        (loop, "reject", False, "a symlink loop"),
        (spaced, "accept", False, "a good problem in a path with spaces and unicode"),
    ):
        g.add(Case(f"path-{len(g.cases):03d}", "path", ("plan", str(path)), expect, path.name, (), what,
                   timeout_s=20 if heavy else 60, heavy=heavy))
    good = str(BASES["one_dirt"])
    for domain, what in ((junk_domain, "a broken domain file"), (work / "nodomain.pddl", "a missing domain"),
                         (BASES["plate"], "a problem given as the domain")):
        g.add(Case(f"domain-arg-{len(g.cases):03d}", "domain-arg", ("plan", good, "--domain", str(domain)),
                   "reject", Path(domain).name, (), f"--domain {what}"))


def _arguments(g: _Gen) -> None:
    one, five, plate = str(BASES["one_dirt"]), str(BASES["fig3_five_dirt"]), str(BASES["plate"])
    work = g.work
    (work / "out dir").mkdir(exist_ok=True)
    (work / "out dir" / "mine.txt").write_text("a user's file in a non-empty folder", encoding="utf-8")
    a_file = g.file("not-a-folder", "x", ".txt")
    sets: list[tuple[tuple[str, ...], str, str]] = [
        (("plan", one, "--formulation", "nope"), "reject", "--formulation"),
        (("plan", one, "--seed", "abc"), "reject", "--seed"),
        (("plan",), "reject", "problem"),
        (("nope",), "reject", "nope"),
        ((), "reject", "command"),
        (("paths", one), "reject", "--formulation"),
        (("paths", one, "-f", "nope"), "reject", "nope"),
        (("paths", five, "-f", "ordered", "--start", "1,2,3"), "reject", "--start"),
        (("paths", five, "-f", "ordered", "--start", "nan,0"), "reject", "--start"),
        (("paths", five, "-f", "ordered", "--end", "inf,0"), "reject", "--end"),
        (("paths", five, "-f", "strict", "--epsilon", "-1"), "reject", "--epsilon"),
        (("paths", five, "-f", "strict", "--epsilon", "nan"), "reject", "--epsilon"),
        (("paths", five, "-f", "strict", "--waypoints", "0"), "reject", "--waypoints"),
        (("paths", five, "-f", "strict", "--waypoints", "3"), "reject", "--waypoints"),
        (("paths", five, "-f", "strict", "--waypoints", "1000000000"), "reject", "--waypoints"),
        (("paths", five, "-f", "ordered", "--surface", "nope"), "reject", "nope"),
        (("paths", one, "-f", "ordered", "--surface", "plate1"), "reject", "plate1"),
        (("render", one, "-o", str(work / "out dir")), "reject", "out dir"),
        (("render", one, "-o", str(work / "x.txt")), "reject", "x.txt"),
        (("render", one, "-o", str(work / "no" / "such" / "x.png")), "reject", "x.png"),
        (("render", one, "-o", str(work / "w.png"), "--width", "0"), "reject", "size"),
        (("render", one, "-o", str(work / "w.png"), "--width", "-5"), "reject", "size"),
        (("render", one, "-o", str(work / "w.png"), "--width", "100000", "--height", "100000"), "reject",
         "size"),
        (("render", one, "-o", str(work / "h.png"), "--height", "abc"), "reject", "--height"),
        (("detect", plate, "--out", str(work / "out dir")), "reject", "out dir"),
        (("detect", plate, "--out", str(work / "overlay.txt")), "reject", "overlay.txt"),
        (("scene", "random", "--dirt", "-1"), "reject", "--dirt"),
        (("scene", "random", "--plates", "-1"), "reject", "--plates"),
        (("scene", "random", "--plates", "100"), "reject", "--plates"),
        (("scene", "random", "--seed", "x"), "reject", "--seed"),
        (("scene", "random", "--radius-min", "nan"), "reject", "radius"),
        (("scene", "random", "--radius-min", "0.05", "--radius-max", "0.01"), "reject", "--radius"),
        (("scene", "random", "-o", str(work / "no" / "s.pddl")), "reject", "s.pddl"),
        (("scene", "random", "-o", str(a_file)), "reject", a_file.name),
        (("eval", "scaling", "--trials", "0", "--out", str(work / "ev0")), "reject", "--trials"),
        (("eval", "scaling", "--workers", "0", "--out", str(work / "ev1")), "reject", "--workers"),
        (("eval", "scaling", "--sizes", "abc", "--out", str(work / "ev2")), "reject", "--sizes"),
        (("eval", "scaling", "--sizes", "3", "--out", str(a_file)), "reject", a_file.name),
        (("eval", "e2e", "--dirt", "5-1", "--out", str(work / "ev3")), "reject", "--dirt"),
        (("eval", "scaling", "--sizes", "3", "--resume", "--force", "--out", str(work / "ev5")), "reject",
         "--resume"),
        (("eval", "scaling", "--sizes", "3", "--resume", "--out", str(work / "out dir")), "reject",
         "out dir"),
        (("eval", "e2e", "--rounds", "0", "--out", str(work / "ev4")), "reject", "--rounds"),
        (("solve", one, "--rounds", "0"), "reject", "--rounds"),
        (("solve", one, "--record", str(work / "rec.txt")), "reject", "rec.txt"),
        (("solve", one, "--formulation", "nope"), "reject", "--formulation"),
        (("solve", one, "--wipe-speed", "-1"), "reject", "--wipe-speed"),
    ]
    for argv, expect, names in sets:
        g.add(Case(f"args-{len(g.cases):03d}", "args", argv, expect, names, (),
                   "tamp-wipe " + " ".join(argv)))
    gui = ("solve", one, "--gui", "--oracle", "--no-motion-planning")
    g.add(Case(f"args-{len(g.cases):03d}", "args", gui, "reject", "--gui", (),
               "solve --gui without a display (DISPLAY unset)", heavy=True))
    scene = work / "badname.pddl"
    named = ("scene", "random", "--name", "a b)", "-o", str(scene))
    g.add(Case(f"scene-name-{len(g.cases):03d}", "args", named, "any", "--name", (),
               "scene random --name 'a b)' then plan it", then=("plan", str(scene))))
    for argv in (("plan", one, "--json"), ("paths", five, "-f", "ordered", "--json"),
                 ("render", one, "-o", str(work / "pipe.png"), "--json"), ("scene", "random"),
                 ("detect", plate, "--json")):
        g.add(Case(f"closed-stdout-{len(g.cases):03d}", "closed-stdout", argv, "any", "", (),
                   "tamp-wipe " + " ".join(argv) + " with stdout closed early", stdout_closed=True))


# ----------------------------------------------------------------------------- checking


def _names(line: str, what: str) -> bool:
    """True when ``line`` names ``what``: a file by its name, an option with or without its dashes."""
    low, word = line.lower(), what.lower()
    return word in low or (word.startswith("-") and word.lstrip("-") in low.replace("_", "-"))


def check(case: Case, out: Outcome) -> list[str]:
    """The contract violations of one outcome (empty when it holds)."""
    v: list[str] = []
    err_lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    if out.hung:
        return [f"hang: no exit within {case.timeout_s:.0f} s"]
    if "Traceback (most recent call last)" in out.stderr or "Exception ignored" in out.stderr:
        last = next((ln for ln in reversed(err_lines) if ln and not ln.startswith(" ")), "")
        v.append(f"traceback on stderr ({last.strip()[:160]})")
    if case.stdout_closed:
        return v  # any exit status is a fair answer to a vanished reader; no traceback
    if out.code not in (0, 1, 2):
        v.append(f"exit status {out.code} (signal {-out.code})" if out.code is not None and out.code < 0
                 else f"exit status {out.code}")
    if case.expect == "reject" and out.code in (0, 1):
        v.append(f"accepted (exit {out.code}) input that must be refused with exit 2")
    if case.expect == "accept" and out.code == 2:
        v.append(f"refused good input: {err_lines[-1][:200] if err_lines else ''}")
    if out.code == 2:
        if len(err_lines) != 1:
            v.append(f"exit 2 with {len(err_lines)} stderr lines, not 1: {' | '.join(err_lines)[:300]}")
        line = err_lines[-1] if err_lines else ""
        if case.names and not _names(line, case.names):
            v.append(f"the message does not name {case.names!r}: {line[:200]!r}")
        rest = re.sub(r"^tamp-wipe( [\w-]+)*: error:", "", line)
        if case.names:
            rest = rest.replace(case.names, "")
        rest = re.sub(r"\S*/\S*", "", rest)
        if len(re.findall(r"[A-Za-z]{2,}", rest)) < 2:
            v.append(f"the message does not say what is wrong: {line[:200]!r}")
        for m in case.mentions:
            if not any(alt in line for alt in m.split("|")):
                v.append(f"the message does not mention {m!r}: {line[:200]!r}")
    if case.then and out.code == 0 and out.then_code not in (0, 1):
        v.append(f"its output cannot be read back: `{' '.join(case.then)}` exits {out.then_code}: "
                 f"{out.then_stderr.strip()[:200]!r}")
    return v


# ----------------------------------------------------------------------------- running


def _limits() -> None:
    """Cap the address space (the soft limit only: a child may set its own, as Fast Downward's does)."""
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, hard))


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1", PYTHONUNBUFFERED="1")
    return env


def _kill_group(proc: subprocess.Popen) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(Exception):
        proc.wait(timeout=10)


def run_subprocess(case: Case, cwd: Path) -> Outcome:
    """Run one case as ``python -m tamp_wipe.cli ARGV`` in its own session."""
    t0 = time.monotonic()
    read_fd, write_fd = os.pipe() if case.stdout_closed else (None, None)
    stdout = write_fd if case.stdout_closed else subprocess.PIPE
    proc = subprocess.Popen([sys.executable, "-m", "tamp_wipe.cli", *case.argv], cwd=cwd, env=_env(),
                            stdin=subprocess.DEVNULL, stdout=stdout, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=_limits)
    if case.stdout_closed:
        os.close(write_fd)  # type: ignore[arg-type]
        os.close(read_fd)  # type: ignore[arg-type]
    try:
        so, se = proc.communicate(timeout=case.timeout_s)
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        return Outcome(None, wall_s=time.monotonic() - t0, hung=True)
    out = Outcome(proc.returncode, (so or b"").decode("utf-8", "replace"), se.decode("utf-8", "replace"),
                  time.monotonic() - t0)
    _kill_group(proc)  # whatever the run left behind in its session
    if case.then and out.code == 0:
        then = run_subprocess(Case(case.name + "-then", case.kind, case.then), cwd)
        out.then_code, out.then_stderr = (None, "hang") if then.hung else (then.code, then.stderr)
    return out


def _driver_main(case_fd: int, status_fd: int) -> None:
    """The driver loop: read a case per line from ``case_fd``, run it in-process, answer on ``status_fd``."""
    import warnings

    warnings.simplefilter("default")
    from tamp_wipe.cli import main

    cases = os.fdopen(case_fd, "r", encoding="utf-8")
    status = os.fdopen(status_fd, "w", encoding="utf-8")
    for line in cases:
        case = Case(**{**json.loads(line), "argv": tuple(json.loads(line)["argv"])})
        out = _in_process(main, case)
        if case.then and out.code == 0:
            then = _in_process(main, Case(case.name, case.kind, tuple(case.then)))
            out.then_code, out.then_stderr = then.code, then.stderr
        status.write(json.dumps(asdict(out)) + "\n")
        status.flush()


def _in_process(main, case: Case) -> Outcome:  # noqa: ANN001
    """Run ``main(argv)`` with fd 1 and 2 captured (fd 1 a dead pipe for ``stdout_closed``)."""
    t0 = time.monotonic()
    with tempfile.TemporaryFile() as so, tempfile.TemporaryFile() as se:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        if case.stdout_closed:
            r, w = os.pipe()
            os.close(r)
            os.dup2(w, 1)
            os.close(w)
        else:
            os.dup2(so.fileno(), 1)
        os.dup2(se.fileno(), 2)
        try:
            try:
                code = main(list(case.argv))
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
                if isinstance(exc.code, str):
                    print(exc.code, file=sys.stderr)
            except BaseException:  # what an uncaught exception does in a real process
                traceback.print_exc()
                code = 1
            with contextlib.suppress(Exception):
                sys.stdout.flush()
        finally:
            with contextlib.suppress(Exception):
                sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        so.seek(0)
        se.seek(0)
        return Outcome(code, so.read().decode("utf-8", "replace"), se.read().decode("utf-8", "replace"),
                       time.monotonic() - t0)


class _Driver:
    """A long-lived driver process; replaced when a case hangs or kills it."""

    def __init__(self, cwd: Path) -> None:
        self.cwd = cwd
        self.proc = subprocess.Popen([sys.executable, __file__, "--driver"], cwd=cwd, env=_env(),
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     start_new_session=True, preexec_fn=_limits)

    def run(self, case: Case) -> Outcome:
        t0 = time.monotonic()
        assert self.proc.stdin is not None and self.proc.stdout is not None
        try:
            self.proc.stdin.write((json.dumps(asdict(case)) + "\n").encode())
            self.proc.stdin.flush()
        except BrokenPipeError:
            return Outcome(self.proc.wait(), stderr="driver died before the case", wall_s=0.0)
        limit = case.timeout_s * (2 if case.then else 1)
        ready, _, _ = select.select([self.proc.stdout], [], [], limit)
        line = self.proc.stdout.readline() if ready else b""
        if not line:
            hung = self.proc.poll() is None
            _kill_group(self.proc)
            return Outcome(None if hung else self.proc.returncode, wall_s=time.monotonic() - t0, hung=hung,
                           stderr="" if hung else "the driver process died during the case")
        return Outcome(**json.loads(line))

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.proc.stdin.close()  # type: ignore[union-attr]
        with contextlib.suppress(Exception):
            self.proc.wait(timeout=30)
        _kill_group(self.proc)


def run_cases(cases: list[Case], work: Path, *, mode: str = "driver", jobs: int = 2,
              log=None) -> list[tuple[Case, Outcome]]:  # noqa: ANN001
    """Run every case (``jobs`` at a time) and check it; results in case order."""
    import threading

    cwd = work / "cwd"
    cwd.mkdir(parents=True, exist_ok=True)
    results: dict[int, tuple[Case, Outcome]] = {}
    queue = list(enumerate(cases))
    lock = threading.Lock()

    def worker() -> None:
        driver = None
        while True:
            with lock:
                if not queue:
                    break
                i, case = queue.pop(0)
            if mode == "subprocess":
                out = run_subprocess(case, cwd)
            else:
                driver = driver if driver is not None and driver.proc.poll() is None else _Driver(cwd)
                out = driver.run(case)
            out.violations = check(case, out)
            with lock:
                results[i] = (case, out)
                if log is not None:
                    log(case, out)
        if driver is not None:
            driver.close()

    threads = [threading.Thread(target=worker) for _ in range(max(1, jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return [results[i] for i in range(len(cases))]


def sample(cases: list[Case], n: int, seed: int = 0) -> list[Case]:
    """``n`` cases, one per kind first (heavy ones left out), the rest at random; seeded."""
    rng = random.Random(seed)
    light = [c for c in cases if not c.heavy]
    rng.shuffle(light)
    picked: list[Case] = []
    for kind in dict.fromkeys(c.kind for c in light):
        picked.append(next(c for c in light if c.kind == kind))
    picked += [c for c in light if c not in picked][: max(0, n - len(picked))]
    return picked[:n]


def describe(case: Case, out: Outcome) -> str:
    """A violation's report: the case, its exact input, what went wrong."""
    lines = [f"{case.name} [{case.kind}] exit {out.code}{' (hung)' if out.hung else ''}: "
             f"tamp-wipe {' '.join(case.argv)}", f"    input: {case.input[:300]}"]
    lines += [f"    - {v}" for v in out.violations]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Generate, run and check; print the violations; exit 1 if any."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workdir", type=Path, default=None,
                   help="where the case files go (default a temp folder)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--mode", choices=("driver", "subprocess"), default="driver")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--sample", type=int, default=0, help="run only N cases (one per kind first)")
    p.add_argument("--report", type=Path, default=None, help="write every outcome as JSON here")
    p.add_argument("--driver", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.driver:
        case_fd, status_fd = os.dup(0), os.dup(1)
        null = os.open(os.devnull, os.O_RDWR)
        os.dup2(null, 0)
        _driver_main(case_fd, status_fd)
        return 0
    work = args.workdir or Path(tempfile.mkdtemp(prefix="tamp_wipe_fuzz_"))
    cases = generate(work / "cases", args.seed)
    if args.sample:
        cases = sample(cases, args.sample, args.seed)
    n_files = len({c.argv[1] for c in cases if c.kind not in ("args", "closed-stdout", "domain-arg")
                   and len(c.argv) > 1})
    print(f"{len(cases)} cases ({n_files} problem files) in {work}, mode {args.mode}", flush=True)
    t0 = time.monotonic()
    results = run_cases(cases, work, mode=args.mode, jobs=args.jobs,
                        log=lambda c, o: print(("FAIL " if o.violations else "ok   ") + f"{c.name} "
                                               f"exit {o.code} {o.wall_s:.1f} s", flush=True))
    bad = [(c, o) for c, o in results if o.violations]
    print(f"\n{len(results) - len(bad)} of {len(results)} cases hold the contract "
          f"({time.monotonic() - t0:.0f} s)")
    for c, o in bad:
        print(describe(c, o))
    if args.report:
        args.report.write_text(json.dumps([{"case": asdict(c), "outcome": asdict(o)} for c, o in results],
                                          indent=1), encoding="utf-8")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
