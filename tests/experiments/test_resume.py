import csv
import json
import re
import signal
import subprocess
import sys
import time

import pytest

from tamp_wipe.cli import main
from tamp_wipe.experiments.base import TrialResult, TrialSpec
from tamp_wipe.experiments.journal import (
    JOURNAL_NAME,
    JournalError,
    JournalWriter,
    RunIdentity,
    read_journal,
)
from tamp_wipe.experiments.registry import get_experiment
from tamp_wipe.experiments.scaling import ScalingExperiment

SCALING = ["eval", "scaling", "--sizes", "4,9", "--trials", "3", "--seed", "5", "--no-progress"]
"""A fast run of 6 tasks."""

WALL_TIME = re.compile(r"time|wall|speed|\bms\b", re.IGNORECASE)
"""Report table columns and rows (by header or first cell) that hold wall times or speeds."""

WALL_SECTION = re.compile(r"^#+ .*wall", re.IGNORECASE)
"""Report sections whose tables are all wall times (e2e's time per stage)."""


def _rows(path, experiment):
    """The CSV's rows without the experiment's timing columns."""
    timing = get_experiment(experiment).timing_columns
    with path.open(newline="") as fh:
        return [{k: v for k, v in r.items() if k not in timing} for r in csv.DictReader(fh)]


def _tables(report):
    """Every Markdown table of a report as rows of cells, wall times and speeds left out.

    A column whose header or a row whose first cell names a time or speed is dropped, and
    so is every table of a section about wall time.
    """
    tables, current, wall_section = [], [], False
    for line in [*report.read_text(encoding="utf-8").splitlines(), ""]:
        if line.startswith("|"):
            current.append([c.strip() for c in line.strip().strip("|").split("|")])
            continue
        if current and not wall_section:
            keep = [i for i, h in enumerate(current[0]) if not WALL_TIME.search(h)]
            tables.append([[row[i] for i in keep if i < len(row)] for row in current
                           if "---" not in row[0] and not WALL_TIME.search(row[0])])
        current = []
        if line.startswith("#"):
            wall_section = bool(WALL_SECTION.match(line))
    return tables


def _same_tables(a, b, experiment, csv_name="trials.csv"):
    """Assert two run folders hold the same trials CSV and report tables, timing aside."""
    rows = _rows(a / csv_name, experiment)
    assert rows and rows == _rows(b / csv_name, experiment)
    tables = _tables(a / "report.md")
    assert any(len(t) > 1 for t in tables), "no table to compare"
    assert tables == _tables(b / "report.md")


def _interrupt_at(monkeypatch, index):
    """Make scaling's trial ``index`` raise KeyboardInterrupt (a Ctrl-C while it runs)."""
    real = ScalingExperiment.trial

    def trial(self, spec):
        if spec.index == index:
            raise KeyboardInterrupt
        return real(self, spec)

    monkeypatch.setattr(ScalingExperiment, "trial", trial)


def _result(i):
    row = {"trial": i, "x": float("nan"), "tags": ("a", "b")}
    return TrialResult(i, (row,), {"v": [i, float("inf")]}, 0.5)


def _identity(seed=0, trials=3):
    specs = [TrialSpec("scaling", i, seed + i, {"n": i}) for i in range(trials)]
    return RunIdentity.of("scaling", {"sizes": (3, 4)}, seed, trials, specs)


def test_journal_keeps_each_trial_and_drops_a_torn_last_line(tmp_path):
    """Appended trials read back (NaN, inf kept; tuples as lists); a last line cut short is dropped."""
    path = tmp_path / JOURNAL_NAME
    with JournalWriter.start(path, _identity()) as journal:
        journal.append(_result(2))
        journal.append(_result(0))
    whole = path.read_bytes()
    with path.open("ab") as fh:
        fh.write(b'{"index":1,"rows":[{"tri')
    contents = read_journal(path)
    assert [r.index for r in contents.results] == [0, 2] and contents.good_bytes == len(whole)
    row = contents.results[0].rows[0]
    assert row["tags"] == ["a", "b"] and row["x"] != row["x"]
    assert contents.results[0].extra == {"v": [0, float("inf")]}
    assert contents.identity == _identity()


def test_corrupt_record_before_the_last_is_refused_with_its_line(tmp_path):
    """A broken record in the middle of the journal is an error naming its line, not a silent drop."""
    path = tmp_path / JOURNAL_NAME
    with JournalWriter.start(path, _identity()) as journal:
        journal.append(_result(0))
    with path.open("ab") as fh:
        fh.write(b"garbage\n")
    with JournalWriter.resume(path, _identity())[0] as journal:  # garbage last: a torn write
        journal.append(_result(1))
    with path.open("ab") as fh:
        fh.write(b"garbage\n" + path.read_bytes().splitlines(keepends=True)[-1])
    with pytest.raises(JournalError, match="line 4"):
        read_journal(path)


def test_identity_difference_names_what_differs():
    """Seed, --trials and options each give their own one-line reason; equal identities none."""
    base = _identity()
    assert base.difference(_identity()) is None
    assert "seed is 0, not 1" in base.difference(_identity(seed=1))
    assert "--trials 3, not 4" in base.difference(_identity(trials=4))
    specs = [TrialSpec("scaling", i, i, {"n": i}) for i in range(3)]
    other = RunIdentity.of("scaling", {"sizes": (3, 5)}, 0, 3, specs)
    assert "sizes [3, 4] there, [3, 5] here" in base.difference(other)


def test_a_locked_journal_is_refused(tmp_path):
    """A second writer on a journal in use gets a clear error instead of interleaving records."""
    path = tmp_path / JOURNAL_NAME
    with JournalWriter.start(path, _identity()):
        with pytest.raises(JournalError, match="in use by another eval"):
            JournalWriter.start(path, _identity())


def test_interrupted_run_is_marked_partial_and_refused_saying_what_is_there(tmp_path, monkeypatch, capsys):
    """A stopped run leaves PARTIAL, partial: true, a flagged report; a plain rerun says why it refuses."""
    out = tmp_path / "run"
    _interrupt_at(monkeypatch, 4)
    assert main([*SCALING, "--out", str(out)]) == 130
    assert len(read_journal(out / JOURNAL_NAME).results) == 4
    marker = (out / "PARTIAL").read_text()
    assert "4 of 6 tasks done" in marker and "--resume" in marker
    summary = json.loads((out / "summary.json").read_text())
    assert summary["partial"] is True and summary["tasks_done"] == 4 and summary["tasks"] == 6
    assert (out / "report.md").read_text().startswith("> **Partial run: this report covers 4 of 6 tasks.**")
    capsys.readouterr()
    monkeypatch.undo()
    assert main([*SCALING, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "partial run of eval scaling (4 of 6 tasks done" in err[0]
    assert "--resume" in err[0] and "--force" in err[0]


def test_resume_completes_to_the_tables_of_an_uninterrupted_run(tmp_path, monkeypatch, capsys):
    """Interrupted at trial 2, then --resume: same CSV and report tables as one whole run; PARTIAL gone."""
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert main([*SCALING, "--out", str(whole)]) == 0
    _interrupt_at(monkeypatch, 2)
    assert main([*SCALING, "--out", str(part)]) == 130
    monkeypatch.undo()
    capsys.readouterr()
    assert main([*SCALING, "--out", str(part), "--resume", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["partial"] is False and summary["resumed"] == 2 and summary["tasks_done"] == 6
    assert not (part / "PARTIAL").exists()
    _same_tables(whole, part, "scaling")


def test_resume_of_another_run_is_refused_and_leaves_the_folder(tmp_path, monkeypatch, capsys):
    """--resume with another seed, --trials or option exits 2 with one line saying what differs."""
    out = tmp_path / "run"
    _interrupt_at(monkeypatch, 1)
    main([*SCALING, "--out", str(out)])
    monkeypatch.undo()
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    for change, why in ((["--seed", "6"], "seed is 5, not 6"), (["--trials", "4"], "--trials 3, not 4"),
                        (["--sizes", "4"], "sizes [4, 9] there, [4] here")):
        capsys.readouterr()
        assert main([*SCALING, "--out", str(out), "--resume", *change]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and why in err[0] and "--force" in err[0]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_resume_and_force_on_other_folders(tmp_path, capsys):
    """--resume starts a missing folder, refuses one without a journal; --force starts again."""
    out = tmp_path / "new"
    assert main([*SCALING, "--out", str(out), "--resume"]) == 0
    assert len(read_journal(out / JOURNAL_NAME).results) == 6
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    capsys.readouterr()
    assert main([*SCALING, "--out", str(mine), "--resume"]) == 2
    assert "no trials journal" in capsys.readouterr().err
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    assert main([*SCALING, "--out", str(out), "--force", "--trials", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["tasks"] == 2
    assert read_journal(out / JOURNAL_NAME).identity.trials == 1


def test_resume_cuts_a_torn_record_and_finishes(tmp_path, capsys):
    """A journal whose last record was cut by a kill resumes: the piece is dropped, the trial rerun."""
    out = tmp_path / "run"
    assert main([*SCALING, "--out", str(out)]) == 0
    journal = out / JOURNAL_NAME
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(b"".join(lines[:3]) + lines[3][:40])
    assert main([*SCALING, "--out", str(out), "--resume"]) == 0
    text = journal.read_bytes()
    assert text.endswith(b"\n") and len(read_journal(journal).results) == 6
    assert all(json.loads(line) for line in text.splitlines())


def _interrupt_subprocess(args, out, after, timeout_s=120.0):
    """Start ``tamp-wipe ARGS`` and send SIGINT once ``after`` trials are in its journal; return it."""
    proc = subprocess.Popen([sys.executable, "-m", "tamp_wipe.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    journal, t0 = out / JOURNAL_NAME, time.monotonic()
    try:
        while proc.poll() is None and time.monotonic() - t0 < timeout_s:
            if journal.exists() and journal.read_bytes().count(b"\n") >= after + 1:
                proc.send_signal(signal.SIGINT)
                break
            time.sleep(0.005)
        _, err = proc.communicate(timeout=timeout_s)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, err


def test_sigint_after_k_trials_then_resume_gives_the_same_tables(tmp_path):
    """A real run interrupted by SIGINT after 2 trials, resumed, reports what an uninterrupted run does."""
    args = ["eval", "scaling", "--sizes", "100", "--trials", "6", "--seed", "3", "--no-progress"]
    part, whole = tmp_path / "part", tmp_path / "whole"
    code, err = _interrupt_subprocess([*args, "--out", str(part)], part, after=2)
    done = len(read_journal(part / JOURNAL_NAME).results)
    assert code == 130 and "Traceback" not in err, err
    assert 2 <= done < 6, f"the run was not interrupted part-way ({done} of 6 trials)"
    assert (part / "PARTIAL").exists()
    assert main([*args, "--out", str(part), "--resume"]) == 0
    assert main([*args, "--out", str(whole)]) == 0
    _same_tables(whole, part, "scaling")


@pytest.mark.slow
def test_e2e_sigint_then_resume_on_two_workers_gives_the_same_tables(tmp_path):
    """e2e interrupted by SIGINT after 1 trial, resumed on 2 workers: the tables of an uninterrupted run."""
    args = ["eval", "e2e", "--trials", "3", "--seed", "11", "--dirt", "1-2", "--plates", "0-1",
            "--no-progress"]
    part, whole = tmp_path / "part", tmp_path / "whole"
    code, err = _interrupt_subprocess([*args, "--out", str(part)], part, after=1, timeout_s=300)
    done = len(read_journal(part / JOURNAL_NAME).results)
    assert code == 130 and "Traceback" not in err, err
    assert 1 <= done < 3
    assert main([*args, "--out", str(part), "--resume", "--workers", "2"]) == 0
    assert main([*args, "--out", str(whole)]) == 0
    _same_tables(whole, part, "e2e")
