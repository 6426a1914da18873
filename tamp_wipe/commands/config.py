"""`tamp-wipe config`: the effective settings, as a TOML settings file.

Every tunable of planning, IK, motion, control, perception and the camera is a key of
one tree (:class:`tamp_wipe.loop.config.SolveConfig`); ``solve``, ``plan``, ``paths``,
``detect`` and ``render`` read it from ``--config settings.toml``, where a key left out
keeps its default. ``tamp-wipe config --show`` prints every key with its default;
``tamp-wipe config --show --config settings.toml`` the settings that file gives (and an
error naming any unknown key or wrong value, exit 2).
"""

from __future__ import annotations

import argparse
import sys

from tamp_wipe.commands._common import add_config_argument, read_settings


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `config` sub-command."""
    p = sub.add_parser("config", help="print the effective settings (TOML)", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_config_argument(p)
    p.add_argument("--show", action="store_true",
                   help="print the effective settings as TOML (the defaults, or --config's)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check ``--config``'s file; with ``--show``, print the settings it gives."""
    from tamp_wipe.loop.settings import settings_toml

    settings = read_settings(args)
    if args.show:
        sys.stdout.write(settings_toml(settings.config))
    elif args.config is not None:
        keys = ", ".join(sorted(settings.keys)) or "none"
        print(f"{args.config}: valid; sets {len(settings.keys)} key(s): {keys}")
    else:
        print("nothing to do: pass --show (and --config FILE to check a settings file)", file=sys.stderr)
        return 2
    return 0
