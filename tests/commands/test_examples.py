"""Shipped problems by name: DOMAIN:NAME anywhere a problem is taken, `examples` lists and copies them."""

import json
from pathlib import Path

import pytest

import tamp_wipe
from tamp_wipe.cli import build_parser, main
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.examples import copy_examples, examples, resolve

SHIPPED = sorted(Path(tamp_wipe.DOMAINS_DIR).glob("*/problems/*.pddl"))


def test_every_shipped_problem_has_a_name_that_resolves_to_it():
    """Each file under domains/*/problems is listed once as DOMAIN:NAME and resolves back to it."""
    refs = {ex.ref: ex.path for ex in examples()}
    assert sorted(refs.values()) == SHIPPED and "wipe:fig3_five_dirt" in refs
    assert all(resolve(ref) == path for ref, path in refs.items())


@pytest.mark.parametrize("ref", ["wipe:fig3_five_dirt", "WIPE:Fig3_Five_Dirt", "wipe:fig3-five-dirt",
                                 "wipe:fig3_five_dirt.pddl"])
def test_names_ignore_case_dashes_and_the_suffix(ref):
    """Case, '-' for '_' and a trailing .pddl name the same problem."""
    assert resolve(ref) == Path(tamp_wipe.DOMAINS_DIR) / "wipe" / "problems" / "fig3_five_dirt.pddl"


def test_the_domain_may_be_named_as_its_pddl_name():
    """wipe-rinse (the (domain ...) name) and wipe_rinse (the folder) are the same domain."""
    assert resolve("wipe-rinse:four_dirt_rinse") == resolve("wipe_rinse:four_dirt_rinse")


def test_an_existing_file_wins_over_a_name(tmp_path, monkeypatch):
    """A file in the working folder called like a name is that file; other text stays a path."""
    monkeypatch.chdir(tmp_path)
    Path("wipe:fig3_five_dirt").write_text("mine")
    assert resolve("wipe:fig3_five_dirt") == Path("wipe:fig3_five_dirt")
    assert resolve("some/dir/p.pddl") == Path("some/dir/p.pddl")


def test_an_unknown_name_lists_the_shipped_ones():
    """wipe:nope is an InvalidArgument naming every shipped problem."""
    with pytest.raises(InvalidArgument) as e:
        resolve("wipe:nope")
    assert "wipe:nope" in str(e.value) and all(ex.ref in str(e.value) for ex in examples())


@pytest.mark.parametrize("command", [["solve"], ["plan"], ["paths", "-f", "ordered"], ["detect"],
                                     ["render", "-o", "x.png"]])
def test_every_command_that_takes_a_problem_takes_a_name(command):
    """solve, plan, paths, detect and render read DOMAIN:NAME as the shipped file."""
    args = build_parser().parse_args([*command, "wipe:plate"])
    assert args.problem == resolve("wipe:plate") and args.problem.is_file()


def test_plan_runs_a_shipped_problem_by_name(capsys):
    """`tamp-wipe plan wipe:one_dirt --json` plans the shipped file, from any folder."""
    assert main(["plan", "wipe:one_dirt", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["problem"] == "one-dirt"


def test_an_unknown_name_on_a_command_exits_2_with_one_line_listing_the_names(capsys):
    """`plan wipe:nope` exits 2; the one line names the shipped problems."""
    with pytest.raises(SystemExit) as e:
        main(["plan", "wipe:nope"])
    err = capsys.readouterr().err.strip()
    assert e.value.code == 2 and len(err.splitlines()) == 1
    assert "wipe:nope" in err and "wipe:fig3_five_dirt" in err


def test_examples_lists_every_shipped_problem(capsys):
    """`tamp-wipe examples` prints one line per problem with its name and file; --json the same."""
    assert main(["examples"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == [ex.ref for ex in examples()]
    assert main(["examples", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["examples"]
    fig3 = next(r for r in rows if r["name"] == "wipe:fig3_five_dirt")
    assert fig3["dirt"] == 5 and Path(fig3["path"]).is_file() and fig3["domain"] == "wipe"


def test_examples_copy_writes_the_package_layout_and_the_copies_load(tmp_path, capsys):
    """--copy DIR writes DIR/DOMAIN/domain.pddl and DIR/DOMAIN/problems/NAME.pddl, byte for byte."""
    from tamp_wipe.task import load_problem

    out = tmp_path / "mine"
    assert main(["examples", "--copy", str(out)]) == 0
    for ex in examples():
        domain = ex.path.parent.parent.name
        copy = out / domain / "problems" / ex.path.name
        assert copy.read_bytes() == ex.path.read_bytes()
        assert (out / domain / "domain.pddl").read_bytes() == ex.domain_path.read_bytes()
        load_problem(copy, out / domain / "domain.pddl")
    printed = capsys.readouterr().out.split()
    assert len(printed) == len(examples()) + len({ex.domain_path for ex in examples()})


def test_examples_copy_never_overwrites_and_copies_nothing_then(tmp_path, capsys):
    """An existing target: exit 2 naming it, the file kept, no other file written."""
    out = tmp_path / "mine"
    mine = out / "wipe" / "problems" / "plate.pddl"
    mine.parent.mkdir(parents=True)
    mine.write_text("my edits")
    assert main(["examples", "--copy", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(mine) in err
    assert mine.read_text() == "my edits"
    assert sorted(p.name for p in out.rglob("*") if p.is_file()) == ["plate.pddl"]


def test_examples_copy_of_some_names_then_more_shares_the_domain_file(tmp_path):
    """Copying one problem, then another of the same domain, keeps the identical domain file."""
    first = copy_examples(tmp_path, ["wipe:plate"])
    second = copy_examples(tmp_path, ["wipe:one_dirt"])
    assert {p.name for p in first} == {"plate.pddl", "domain.pddl"}
    assert [p.name for p in second] == ["one_dirt.pddl"]


def test_examples_copy_onto_a_file_exits_2(tmp_path, capsys):
    """DIR that is a file is refused (one line), the file untouched."""
    f = tmp_path / "f"
    f.write_text("x")
    assert main(["examples", "--copy", str(f)]) == 2
    assert "not a folder" in capsys.readouterr().err and f.read_text() == "x"


def test_examples_with_an_unknown_name_exits_2(capsys):
    """`examples wipe:nope` exits 2 listing the names."""
    assert main(["examples", "wipe:nope"]) == 2
    assert "wipe:one_dirt" in capsys.readouterr().err
