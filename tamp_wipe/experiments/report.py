"""Report helpers shared by the experiments: CSV rows, statistics, Markdown tables, plots."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.experiments.base import RunInfo, TrialResult


def all_rows(results: Sequence[TrialResult]) -> list[dict[str, Any]]:
    """Every CSV row of every trial, in trial order."""
    return [row for r in results for row in r.rows]


def _cell(v: Any) -> Any:
    if isinstance(v, bool) or v is None:
        return v
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    if isinstance(v, (list, tuple, dict)):
        return json.dumps(v)
    return v


def write_rows_csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    """Write flat dict rows to CSV: columns in first-seen order, floats at full precision."""
    names: list[str] = []
    for r in rows:
        names += [k for k in r if k not in names]
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=names, restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(v) for k, v in r.items()})
    return path


def finite(values: Iterable[Any]) -> np.ndarray:
    """The finite numbers among ``values`` (None, NaN and non-numbers dropped)."""
    out = []
    for v in values:
        if isinstance(v, bool):
            out.append(float(v))
        elif isinstance(v, (int, float)) and math.isfinite(v):
            out.append(float(v))
    return np.asarray(out, float)


def describe(values: Iterable[Any]) -> dict[str, float | int]:
    """n, mean, median, min, max of the finite values (NaN when there are none)."""
    a = finite(values)
    if not a.size:
        return {"n": 0, "mean": math.nan, "median": math.nan, "min": math.nan, "max": math.nan}
    return {
        "n": int(a.size),
        "mean": float(a.mean()),
        "median": float(np.median(a)),
        "min": float(a.min()),
        "max": float(a.max()),
    }


def fmt(v: Any, spec: str = ".3g") -> str:
    """A table cell: numbers with ``spec``, NaN/None as ``n/a``."""
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "n/a" if not math.isfinite(float(v)) else format(float(v), spec)
    return str(v)


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """Lines of a Markdown table (cells already formatted or formatted with :func:`fmt`)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(c if isinstance(c, str) else fmt(c) for c in r) + " |")
    return lines


def run_section(run: RunInfo, results: Sequence[TrialResult]) -> list[str]:
    """The report's "Run" lines: command, seed, workers, wall time, time per trial."""
    walls = [r.wall_s for r in results]
    lines = ["## Run", ""]
    if run.command:
        lines += ["Command:", "", f"    {run.command}", ""]
    lines += [
        f"- {len(results)} trials (seed {run.seed}) on {run.workers} worker(s), executor "
        f"`{run.executor}`: {run.wall_s:.1f} s wall",
        f"- time per trial in its worker: median {fmt(np.median(walls) if walls else math.nan)} s, "
        f"max {fmt(max(walls, default=math.nan))} s, sum {sum(walls):.1f} s",
        "- the same command and seed give the same tables, except the timing columns",
        "",
    ]
    return lines


def doc_body(doc: str | None) -> str:
    """A module docstring without its first paragraph, on one line, RST roles as Markdown code."""
    import re

    body = (doc or "").strip().split("\n\n", 1)[-1]
    body = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", body).replace("``", "`")
    return " ".join(body.split())


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def json_ready(obj: Any) -> Any:
    """``obj`` with NaN/inf as None, tuples as lists, numpy values as Python values."""
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(float(obj)) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, Mapping):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: Path, obj: Any) -> Path:
    """Write a JSON file (NaN/inf become null)."""
    path.write_text(json.dumps(json_ready(obj), indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return path
