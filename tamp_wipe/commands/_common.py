"""Argument helpers shared by the sub-commands: inputs, seeds, output files, JSON on stdout.

Output files are checked before any work (:func:`output_path`) and written through
:func:`atomic_output`: into a temporary file beside the target, moved into place only when
the command succeeds, so an interrupted or failed run leaves no half-written file and
destroys no earlier one, and concurrent runs writing one path each leave a whole file.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.interrupt import deferred

if TYPE_CHECKING:
    from tamp_wipe.loop.config import SolveConfig
    from tamp_wipe.loop.settings import Settings


def problem_file(text: str) -> Path:
    """A PROBLEM argument: a PDDL file, or a shipped problem's ``DOMAIN:NAME`` (argparse ``type``)."""
    from tamp_wipe.examples import resolve

    try:
        return resolve(text)
    except InvalidArgument as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_problem_argument(parser: argparse.ArgumentParser, *, optional: bool = False) -> None:
    """Add PROBLEM (a file or ``DOMAIN:NAME``; may be left out if ``optional``) and ``--domain``."""
    parser.add_argument("problem", type=problem_file, metavar="PROBLEM", nargs="?" if optional else None,
                        help="PDDL problem file, or a shipped problem as DOMAIN:NAME "
                             "(e.g. wipe:fig3_five_dirt; 'tamp-wipe examples' lists them)")
    parser.add_argument(
        "--domain", type=Path, default=None,
        help="PDDL domain file (default: the shipped domain the problem's (:domain NAME) names)",
    )


def add_config_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--config SETTINGS.toml`` (read by :func:`read_settings`)."""
    parser.add_argument(
        "--config", type=Path, default=None, metavar="SETTINGS.toml",
        help="settings file (TOML): planner, IK, motion, controller, detector and camera "
             "settings; 'tamp-wipe config --show' prints every key with its default",
    )


def add_planner_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--planner ENGINE`` (applied by :func:`with_planner`)."""
    parser.add_argument(
        "--planner", default=None, metavar="ENGINE",
        help="task planner: fast-downward (built in, the default) or an installed unified-planning "
             "one-shot planner, e.g. fast-downward-opt (pip install 'tamp-wipe[up]'); an unknown "
             "name lists the installed ones",
    )


def with_planner(config: SolveConfig, args: argparse.Namespace) -> SolveConfig:
    """``config`` with ``--planner``'s engine, if given; the engine (given or the file's) checked.

    Raises:
        InvalidArgument: An engine that is not installed (the message names the installed ones).
    """
    from dataclasses import replace

    from tamp_wipe.task.up_bridge import check_planner

    if getattr(args, "planner", None) is not None:
        config = replace(config, task_planner=replace(config.task_planner, planner=args.planner))
    check_planner(config.task_planner.planner)
    return config


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--robot NAME`` (applied by :func:`with_robot`)."""
    parser.add_argument(
        "--robot", default=None, metavar="NAME",
        help="the arm: an installed robot description (default iiwa14, or the settings file's "
             "[robot] name); an unknown name lists the installed ones",
    )


def with_robot(config: SolveConfig, args: argparse.Namespace) -> SolveConfig:
    """``config`` with ``--robot``'s robot, if given.

    Raises:
        InvalidArgument: No robot of that name is installed (the message lists them).
    """
    from dataclasses import replace

    from tamp_wipe.robots import RobotConfig

    name = getattr(args, "robot", None)
    return config if name is None else replace(config, robot=RobotConfig(name=name))


def camera_noise_preset(text: str) -> str:
    """A ``--camera-noise`` value: a sensor preset's name (argparse ``type``)."""
    from tamp_wipe.sim.sensor import PRESETS

    if text not in PRESETS:
        raise argparse.ArgumentTypeError(f"unknown preset {text!r} (known: {', '.join(PRESETS)})")
    return text


def add_camera_noise_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--camera-noise PRESET`` and ``--camera-seed S`` (applied by :func:`with_camera_noise`)."""
    from tamp_wipe.sim.sensor import DEFAULT_PRESET, PRESETS

    parser.add_argument(
        "--camera-noise", type=camera_noise_preset, default=None, metavar="PRESET",
        help=f"sensor model of the camera: {', '.join(PRESETS)} (default: the settings' "
             f"camera.noise, {DEFAULT_PRESET}; ideal = the renderer's exact frames)",
    )
    parser.add_argument("--camera-seed", type=seed_value, default=None, metavar="S",
                        help="seed of the camera's noise (default: the settings' camera.noise_seed, 0)")


def with_camera_noise(config: SolveConfig, args: argparse.Namespace) -> SolveConfig:
    """``config`` with ``--camera-noise`` and ``--camera-seed`` put into its camera settings."""
    from dataclasses import replace

    changes = {k: v for k, v in (("noise", getattr(args, "camera_noise", None)),
                                 ("noise_seed", getattr(args, "camera_seed", None))) if v is not None}
    return replace(config, camera=replace(config.camera, **changes)) if changes else config


def read_settings(args: argparse.Namespace) -> Settings:
    """The settings of ``--config`` (the defaults without one), and the keys the file set.

    Raises:
        InvalidArgument: An unreadable file, invalid TOML, an unknown key or a bad value.
    """
    from tamp_wipe.loop.config import SolveConfig
    from tamp_wipe.loop.settings import Settings, load_settings

    path = getattr(args, "config", None)
    return load_settings(path) if path is not None else Settings(SolveConfig(), frozenset())


def xy_pair(text: str) -> tuple[float, float]:
    """Parse ``X,Y`` into two finite floats [m] (argparse ``type``)."""
    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y in metres, got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"expected finite X,Y, got {text!r}")
    return x, y


MAX_SEED = 2**32 - 1
"""Largest ``--seed`` (numpy's seeds are 32-bit unsigned integers)."""


def seed_value(text: str) -> int:
    """Parse a ``--seed``: an integer in [0, 2^32 - 1] (argparse ``type``)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer seed, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"seed must be in [0, {MAX_SEED}], got {value}")
    return value


def same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name one file (through symbolic or hard links too)."""
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (yet)
        return Path(a).resolve() == Path(b).resolve()


def output_path(path: Path, *, suffixes: tuple[str, ...], inputs: Sequence[Path | None] = ()) -> Path:
    """Check, before any work, that an output file can be written at ``path``.

    Args:
        path: Where the user asked the output to go.
        suffixes: Accepted file types (lower case, with the dot).
        inputs: Files the command reads (problem, domain): never overwritten.

    Returns:
        ``path``.

    Raises:
        InvalidArgument: Unknown suffix; the path is one of ``inputs``; it exists and is not
            a regular file (a folder, a FIFO, a device); its folder is missing, not a folder
            or does not let a file be created in it.
    """
    for given in inputs:
        if given is not None and same_file(path, Path(given)):
            raise InvalidArgument(f"{path}: refusing to overwrite the input file {given}")
    if path.suffix.lower() not in suffixes:
        raise InvalidArgument(f"{path}: output must end in {' or '.join(suffixes)}")
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise InvalidArgument(f"{path}: cannot write here ({exc.strerror})") from None
    if mode is not None and stat.S_ISDIR(mode):
        raise InvalidArgument(f"{path}: is a folder; give a file name ending in {' or '.join(suffixes)}")
    if mode is not None and not stat.S_ISREG(mode):
        raise InvalidArgument(f"{path}: exists and is not a regular file (a FIFO, socket or device)")
    parent = path.parent
    if not parent.exists():
        raise InvalidArgument(f"{path}: folder {parent} does not exist")
    if not parent.is_dir():
        raise InvalidArgument(f"{path}: {parent} is not a folder")
    with deferred():  # a probe, not os.access: it also sees read-only file systems, and root
        try:
            fd, probe = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".probe", dir=parent)
        except OSError as exc:
            raise InvalidArgument(f"{path}: cannot write in folder {parent} ({exc.strerror})") from None
        os.close(fd)
        os.unlink(probe)
    return path


@contextlib.contextmanager
def atomic_output(path: Path, *, overwrite: bool = True) -> Iterator[Path]:
    """Yield a temporary file beside ``path`` to write; move it to ``path`` if the block succeeds.

    The temporary file keeps ``path``'s suffix (writers choose the format by it) and is
    removed when the block raises or is interrupted. The move is atomic (``os.replace``);
    with ``overwrite=False`` it refuses an existing ``path`` (also one created meanwhile by
    a concurrent run).

    Raises:
        InvalidArgument: The temporary file cannot be created or moved (a read-only or
            full file system, ...), or ``path`` exists and ``overwrite`` is False.
    """
    tmp: Path | None = None
    try:
        with deferred():  # a stop between creating the file and holding its name would leave it
            try:
                fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".partial{path.suffix}",
                                            dir=path.parent)
            except OSError as exc:
                raise InvalidArgument(f"{path}: cannot write here ({exc.strerror})") from None
            tmp = Path(name)
            os.close(fd)
        yield tmp
        _publish(tmp, path, overwrite=overwrite)
    finally:
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()


def _publish(tmp: Path, path: Path, *, overwrite: bool) -> None:
    """Move ``tmp`` to ``path`` atomically (refusing an existing ``path`` unless ``overwrite``)."""
    try:
        with contextlib.suppress(OSError):  # the mode a plain open() would give, not mkstemp's 0600
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        if overwrite:
            os.replace(tmp, path)
            return
        try:
            os.link(tmp, path)  # fails if path exists, atomically
        except FileExistsError:
            raise InvalidArgument(f"{path} exists; pass --force to overwrite it") from None
        except OSError:  # no hard links on this file system: exclusive create, then copy
            with open(path, "xb") as dst, open(tmp, "rb") as src:
                dst.write(src.read())
    except FileExistsError:
        raise InvalidArgument(f"{path} exists; pass --force to overwrite it") from None
    except OSError as exc:
        raise InvalidArgument(f"{path}: cannot write ({exc.strerror})") from None


def progress_lines(args: argparse.Namespace) -> Callable[[str], None] | None:
    """Where a long command's progress lines go: the log at -v, else stderr if it is a terminal.

    None (no progress) with ``--json`` (unless -v) or ``-q``.
    """
    log = logging.getLogger("tamp_wipe.commands")
    if log.isEnabledFor(logging.INFO):
        return log.info
    if getattr(args, "json", False) or not log.isEnabledFor(logging.WARNING) or not sys.stderr.isatty():
        return None
    return lambda line: print(line, file=sys.stderr, flush=True)


def print_json(obj: Any) -> None:
    """Print one JSON object on stdout (NaN/inf become null)."""
    json.dump(_clean(obj), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def _clean(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _clean(obj.tolist())
    return obj
