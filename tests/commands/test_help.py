"""Plain-text --help with examples that parse, for every command."""

import argparse
import re
import shlex

import pytest

from tamp_wipe.cli import build_parser, main
from tamp_wipe.commands._help import plain

MARKUP = re.compile(r"``|:(mod|func|class|meth|data|attr|exc):`|`")


def _parsers():
    """(prog, parser) for the top parser and every sub-command, nested ones included."""
    out, todo = [], [build_parser()]
    while todo:
        p = todo.pop()
        out.append((p.prog, p))
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                todo.extend(dict.fromkeys(a.choices.values()))
    return out


PARSERS = _parsers()


@pytest.mark.parametrize("prog,parser", PARSERS, ids=[p for p, _ in PARSERS])
def test_help_is_plain_text_with_examples(prog, parser):
    """No Sphinx markup (``x``, :mod:`x`) in any --help, and each has an 'examples:' section."""
    text = parser.format_help()
    assert not MARKUP.search(text), MARKUP.search(text)
    assert "\nexamples:\n  tamp-wipe " in text or "\nexamples:\n  python -m tamp_wipe" in text


@pytest.mark.parametrize("prog,parser", PARSERS, ids=[p for p, _ in PARSERS])
def test_every_example_parses(prog, parser):
    """The example command lines of every --help are valid for the parser (an example that rots fails)."""
    examples = parser.epilog.split("examples:\n", 1)[1].splitlines()
    for line in examples:
        words = shlex.split(line)
        if words[:3] == ["python", "-m", "tamp_wipe"]:
            continue
        assert words[0] == "tamp-wipe"
        build_parser().parse_args(words[1:])  # SystemExit(2) on a bad example


def test_domain_help_names_the_real_default():
    """--domain's default is the shipped domain the problem names, not always domains/wipe."""
    text = build_parser()._subparsers._group_actions[0].choices["plan"].format_help()
    assert "domains/wipe/domain.pddl" not in text and "(:domain NAME)" in text


def test_plain_removes_roles_and_literals():
    """Roles become their target (the last part with ~), literals their text."""
    assert plain("``a`` :mod:`tamp_wipe.x` :func:`~a.b.c` :class:`T <a.T>` `t`") == "a tamp_wipe.x c T t"
    assert plain("Usage::") == "Usage:"


def test_top_help_mentions_shipped_names(capsys):
    """`tamp-wipe --help` says PROBLEM may be DOMAIN:NAME and points at `examples`."""
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "DOMAIN:NAME" in out and "tamp-wipe examples" in out
