"""A run's last write: its remaining samples and its closing attributes go to the file in
one atomic rewrite (drillsim.output.RunWriter.finish), the wall time measured once the
samples are written, so that it includes their writing; a disk that cannot take them
leaves the file at its last write, marked incomplete, and the run fails with the error.

(Each rewrite copies the file, a second one for the attributes alone cost 3-4 ms of
every run, the CHANGELOG's figures.)"""

from __future__ import annotations

from pathlib import Path

import h5py
import pytest

from drillsim import output, simulation
from drillsim.config.loader import load_plan
from drillsim.errors import SolverError

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "configs" / "horizontal_well.yaml"
OVERRIDES = ["simulation.segment_length=30", "simulation.duration=0.5",
             "operation.mode=rotating_off_bottom"]


@pytest.fixture
def jobs(monkeypatch) -> list[dict]:
    """What each rewrite of the run's file carried: sample range and attribute names."""
    seen: list[dict] = []
    publish = output.RunWriter._publish

    def recording(self, job):
        seen.append({"start": job["start"], "upto": job["upto"],
                     "attrs": sorted(job["attrs"] or {}),
                     "measured": job.get("measured") is not None})
        return publish(self, job)

    monkeypatch.setattr(output.RunWriter, "_publish", recording)
    return seen


def test_the_last_samples_and_the_closing_attributes_are_one_rewrite(jobs, tmp_path):
    out = tmp_path / "run.h5"
    result = simulation.run(load_plan(PLAN, OVERRIDES), out)
    assert result.complete
    with h5py.File(out) as f:
        rows = len(f["time"])
        wall = float(f.attrs["wall_time_s"])
        factor = float(f.attrs["realtime_factor"])
        assert bool(f.attrs["complete"])
    last = jobs[-1]
    # the last rewrite wrote samples (not the attributes alone) up to the file's end
    assert last["start"] < last["upto"] == rows, jobs
    assert "complete" in last["attrs"] and last["measured"], jobs
    # no rewrite before it carried the closing attributes
    assert all("complete" not in job["attrs"] for job in jobs[:-1]), jobs
    # the file and the result give the same wall time (measured by the last write)
    assert result.wall_time == pytest.approx(wall, rel=0, abs=0)
    assert factor == pytest.approx(result.simulated_time / wall, rel=1e-12)


def test_a_full_disk_at_the_last_write_keeps_the_file_marked_incomplete(monkeypatch,
                                                                        tmp_path):
    out = tmp_path / "run.h5"
    finish = output.RunWriter.finish
    space = output.RunWriter._space
    closing = [False]

    def finishing(self, *args, **kwargs):
        closing[0] = True
        return finish(self, *args, **kwargs)

    def no_room_at_the_end(self, start, end):
        need, free = space(self, start, end)
        return (need, 0) if closing[0] else (need, free)

    monkeypatch.setattr(output.RunWriter, "finish", finishing)
    monkeypatch.setattr(output.RunWriter, "_space", no_room_at_the_end)
    with pytest.raises(SolverError, match="No space left on device"):
        simulation.run(load_plan(PLAN, OVERRIDES), out)
    with h5py.File(out) as f:  # readable, at its last write, and says why it ends there
        assert not bool(f.attrs["complete"])
        assert "No space left on device" in f.attrs["error"]
        assert float(f.attrs["wall_time_s"]) > 0
        assert len(f["time"]) == len(f["surface/hookload"])  # whole samples only

