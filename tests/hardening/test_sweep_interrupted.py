"""Issue 18.12: after an interrupted sweep the progress never counts past the total
("[10/6]": an interrupted pool reported finished cases again) and summary.csv never
says "not run" for a case whose file finished (its result lost with the worker).

The pool is replaced by a stand-in that behaves as the interrupted pool did (report
every case twice, lose the result of a case that finished on disk), so the test needs
no signals and no simulation; drillsim.sweep.runner.execute_study is the real one.
"""

from __future__ import annotations

import csv

from drillsim.sweep import runner
from drillsim.sweep.study import load_study
from drillsim.sweep.table import STATUS_OK
from tests.hardening.conftest import HORIZONTAL


def _study(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(f"base: {HORIZONTAL}\noutput: out\n"
                    "grid:\n  operation.surface_rpm: [40, 60, 80]\n"
                    "  simulation.duration: [0.05, 0.1]\n")
    return load_study(path)


def test_progress_never_counts_past_the_total(tmp_path, monkeypatch):
    def interrupted_pool(jobs, rows, workers, done):
        for job in jobs:  # each case reported twice, as _interrupt_pool did
            row = rows[job.index]
            done(row)
            done(row)
        return True

    monkeypatch.setattr(runner, "run_local", interrupted_pool)
    seen = []
    report = runner.execute_study(_study(tmp_path), workers=1,
                                  progress=lambda n, total, row: seen.append((n, total)))
    assert report.interrupted
    assert seen and all(n <= total for n, total in seen)
    assert max(n for n, _ in seen) == seen[0][1] == 6


def test_a_case_finished_on_disk_is_not_reported_as_not_run(tmp_path, monkeypatch):
    finished = {}

    def interrupted_pool(jobs, rows, workers, done):
        finished["path"] = jobs[0].path  # finished on disk; its result never came back
        return True

    def fake_finished(path, digest):
        return {"wob_mean": 1.0} if path == finished.get("path") else None

    monkeypatch.setattr(runner, "run_local", interrupted_pool)
    monkeypatch.setattr(runner, "finished_metrics", fake_finished)
    report = runner.execute_study(_study(tmp_path), workers=1)
    assert report.interrupted
    first = report.rows[0]
    assert first.status == STATUS_OK and first.error == ""
    with open(report.summary, newline="") as handle:
        table = list(csv.DictReader(handle))
    assert "not run" not in " ".join(table[0].values())
    assert all("not run" in " ".join(r.values()) for r in table[1:])
