"""What every parser shares: plain-text help with examples, and ``-v``/``-q``.

The help texts are the modules' docstrings, written for Sphinx; :func:`plain` removes the
markup (````x````, ``:mod:`x```, ``:func:`~a.b```) so ``--help`` reads as plain text.
:func:`finish` applies it to every parser, adds each command's examples (:data:`EXAMPLES`)
and the verbosity options, and keeps the docstrings' line breaks.
"""

from __future__ import annotations

import argparse
import re

EXAMPLES: dict[str, tuple[str, ...]] = {
    "tamp-wipe": (
        "tamp-wipe examples",
        "tamp-wipe solve wipe:fig3_five_dirt --json",
        "tamp-wipe plan my_problem.pddl",
        "python -m tamp_wipe COMMAND --help",
    ),
    "solve": (
        "tamp-wipe solve wipe:fig3_five_dirt --json",
        "tamp-wipe solve wipe:plate --oracle --record run.mp4",
        "tamp-wipe solve my_problem.pddl --config settings.toml -v",
    ),
    "plan": (
        "tamp-wipe plan wipe:fig3_five_dirt",
        "tamp-wipe plan wipe_rinse:four_dirt_rinse --json",
        "tamp-wipe plan wipe:plate --planner fast-downward-opt",
    ),
    "paths": (
        "tamp-wipe paths wipe:fig3_five_dirt --formulation ordered",
        "tamp-wipe paths wipe:fig3_five_dirt -f strict --waypoints 30 --json",
    ),
    "detect": (
        "tamp-wipe detect wipe:fig3_five_dirt",
        "tamp-wipe detect wipe:plate --out overlay.png --json",
        "tamp-wipe detect wipe:plate --camera-noise webcam-like --camera-seed 3",
        "tamp-wipe detect --image rgb.png --depth depth.npy --camera camera.json --plates plates.json",
    ),
    "render": (
        "tamp-wipe render wipe:plate -o top.png",
        "tamp-wipe render wipe:plate -o rgb.png --depth depth.npy --camera camera.json --plates plates.json "
        "--camera-noise realsense-like",
    ),
    "reach": (
        "tamp-wipe reach -o reach.png",
        "tamp-wipe reach wipe:moved_table --robot panda -o reach.png --json",
    ),
    "scene": ("tamp-wipe scene random --dirt 8 --plates 1 --seed 3 -o random.pddl",),
    "random": (
        "tamp-wipe scene random --dirt 8 --plates 1 --seed 3 -o random.pddl",
        "tamp-wipe scene random --dirt 1000 --radius-min 0.003 --radius-max 0.003 --min-gap 0",
    ),
    "examples": (
        "tamp-wipe examples",
        "tamp-wipe examples --copy my_problems",
        "tamp-wipe examples --copy my_problems wipe:plate",
    ),
    "eval": (
        "tamp-wipe eval formulations --trials 5 --out out/formulations",
        "tamp-wipe eval scaling --sizes 200,1000 --json",
    ),
    "formulations": ("tamp-wipe eval formulations --trials 5 --out out/formulations",),
    "e2e": ("tamp-wipe eval e2e --trials 3 --workers 2 --out out/e2e",),
    "perception": ("tamp-wipe eval perception --trials 10 --out out/perception",),
    "scaling": ("tamp-wipe eval scaling --sizes 200,1000 --trials 3 --out out/scaling",),
    "config": (
        "tamp-wipe config --show",
        "tamp-wipe config --show --config settings.toml",
    ),
    "completion": (
        "tamp-wipe completion bash",
        "tamp-wipe completion zsh",
    ),
}
"""Example command lines per command (the last word of the parser's ``prog``)."""

_ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|obj|exc|ref):`(~?)([^`<]+?)(?:\s*<[^>]*>)?`")
_LITERAL = re.compile(r"``([^`]+)``")
_TICK = re.compile(r"`([^`]+)`")


def plain(text: str | None) -> str | None:
    """``text`` without Sphinx markup: roles become their target, literals their text.

    >>> plain("The ``tamp-wipe`` command: see :mod:`tamp_wipe.commands` and :func:`~a.b.c`.")
    'The tamp-wipe command: see tamp_wipe.commands and c.'
    """
    if text is None:
        return None
    text = _ROLE.sub(lambda m: m[2].rsplit(".", 1)[-1] if m[1] else m[2], text)
    text = _LITERAL.sub(r"\1", text)
    text = _TICK.sub(r"\1", text)
    return re.sub(r"(\w)::$", r"\1:", text, flags=re.MULTILINE)


def add_verbosity(parser: argparse.ArgumentParser, depth: int = 0) -> None:
    """``-v``/``--verbose`` and ``-q``/``--quiet`` (repeatable) on one parser.

    Each level of sub-command counts into its own ``verbose<depth>``/``quiet<depth>``, so
    the flags given before and after a command add up (``tamp-wipe -v solve ... -v`` is
    ``-vv``); :func:`verbosity` sums them.
    """
    group = parser.add_argument_group("output")
    group.add_argument("-v", "--verbose", action="count", default=0, dest=f"verbose{depth}",
                       help="say more on stderr (-v: progress and choices, -vv: debugging)")
    group.add_argument("-q", "--quiet", action="count", default=0, dest=f"quiet{depth}",
                       help="say less on stderr (-q: errors only: no warnings, no progress)")


def is_verbosity_key(key: str) -> bool:
    """Whether ``key`` of a parsed namespace is one of the ``-v``/``-q`` counts (not a run option)."""
    for word in ("verbose", "quiet"):
        if key.startswith(word) and key[len(word):].isdigit():
            return True
    return False


def verbosity(args: argparse.Namespace) -> int:
    """The ``-v`` count less the ``-q`` count, over every level of sub-command."""
    counts = vars(args)
    more = sum(int(v) for k, v in counts.items() if is_verbosity_key(k) and k.startswith("verbose"))
    less = sum(int(v) for k, v in counts.items() if is_verbosity_key(k) and k.startswith("quiet"))
    return more - less


def finish(parser: argparse.ArgumentParser, depth: int = 0) -> None:
    """Plain help, examples and ``-v``/``-q`` on ``parser`` and every sub-command below it."""
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.description = plain(parser.description)
    name = parser.prog.split()[-1]
    if parser.epilog is None and name in EXAMPLES:
        parser.epilog = "examples:\n" + "\n".join(f"  {line}" for line in EXAMPLES[name])
    add_verbosity(parser, depth)
    for action in parser._actions:
        action.help = plain(action.help) if isinstance(action.help, str) else action.help
        if isinstance(action, argparse._SubParsersAction):
            for choice in action._choices_actions:
                choice.help = plain(choice.help)
            for sub in dict.fromkeys(action.choices.values()):
                finish(sub, depth + 1)
