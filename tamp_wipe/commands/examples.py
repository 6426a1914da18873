"""`tamp-wipe examples`: list the shipped problems, or copy them out.

Every command that takes a PROBLEM also takes a shipped problem's name, DOMAIN:NAME.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from tamp_wipe.commands._common import print_json
from tamp_wipe.examples import Example, copy_examples, select


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `examples` sub-command."""
    p = sub.add_parser("examples", help="list the shipped problems (DOMAIN:NAME) or copy them out",
                       description=__doc__)
    p.add_argument("names", nargs="*", metavar="DOMAIN:NAME", help="only these problems (default: all)")
    p.add_argument("--copy", type=Path, default=None, metavar="DIR",
                   help="copy the problems and their domains into DIR (DIR/DOMAIN/problems/NAME.pddl); "
                        "an existing file is never overwritten (exit 2 naming it, nothing copied)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """List or copy; exit 0, or 2 for an unknown name or a file in the way."""
    if args.copy is not None:
        written = copy_examples(args.copy, args.names)
        if args.json:
            print_json({"copied": [str(p) for p in written]})
        else:
            for path in written:
                print(path)
        return 0
    rows = [_describe(ex) for ex in select(args.names)]
    if args.json:
        print_json({"examples": rows})
        return 0
    width = max(len(str(r["name"])) for r in rows)
    for r in rows:
        print(f"{r['name']:<{width}}  {r['dirt']:>2} dirt, {r['plates']} plate(s)  {r['path']}")
    return 0


def _describe(ex: Example) -> dict[str, object]:
    """Name, file and counts of one shipped problem."""
    from tamp_wipe.task import load_problem

    lp = load_problem(ex.path, ex.domain_path)
    return {"name": ex.ref, "path": str(ex.path), "domain": lp.domain_name, "problem": lp.name,
            "dirt": len(lp.scene.dirt), "plates": len(lp.scene.plates)}
