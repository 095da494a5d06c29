"""Determinism (issue 7.3): the same plan and version give bit-identical HDF5 datasets
on a rerun, and a sweep gives the same per-case datasets and summary values whatever
the number of workers.

Compared: every dataset's dtype, shape and bytes, every dataset attribute, and every
root attribute except the ones that hold timing (`created`, `wall_time_s`,
`realtime_factor`).
"""

from __future__ import annotations

import csv
import re
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim import simulation
from drillsim.config.loader import load_plan, load_plan_text

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"

# root attributes that hold timing (wall clock), which a rerun changes
TIMING = re.compile(r"^(created|wall_time_s|realtime_factor)$|wall|elapsed|timing")
SUMMARY_TIMING = ("wall_time_s", "realtime_factor")


def datasets(path: Path) -> dict[str, tuple]:
    """name -> (dtype, shape, bytes, attributes) of every dataset in the file."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                data = obj[...]
                attrs = {k: _plain(v) for k, v in obj.attrs.items()
                         if k not in ("DIMENSION_LIST", "REFERENCE_LIST")}
                out[name] = (str(data.dtype), data.shape, np.ascontiguousarray(data).tobytes(),
                             attrs)
        f.visititems(visit)
    return out


def root_attributes(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        return {k: _plain(v) for k, v in f.attrs.items() if not TIMING.search(k)}


def _plain(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return (str(value.dtype), value.shape, value.tobytes())
    if isinstance(value, np.generic):
        return value.item()
    return value


def assert_same_file(a: Path, b: Path) -> None:
    da, db = datasets(a), datasets(b)
    assert sorted(da) == sorted(db)
    assert len(da) > 20
    differ = [name for name in da if da[name] != db[name]]
    assert not differ, f"datasets differ between {a.name} and {b.name}: {differ}"
    ra, rb = root_attributes(a), root_attributes(b)
    assert sorted(ra) == sorted(rb)
    differ = [k for k in ra if ra[k] != rb[k]]
    assert not differ, f"root attributes differ: {differ}"


def _run(loaded, out: Path) -> Path:
    result = simulation.run(loaded, out)
    assert result.complete
    return out


PLANS = {
    # the fixed-step integrator, rotating off bottom with the motor and the agitator
    "horizontal": ("horizontal_well.yaml", ["simulation.duration=1.5"]),
    # drilling: bit-rock contact, autodriller
    "rotary drilling": ("horizontal_well_rotary.yaml", ["simulation.duration=1.5"]),
    # LSODA with the smooth friction
    "lsoda": ("vertical_well.yaml", ["simulation.duration=1", "simulation.integrator.method=lsoda"]),
}


@pytest.mark.parametrize("name", sorted(PLANS))
def test_rerun_gives_identical_datasets(name, tmp_path):
    plan, overrides = PLANS[name]
    loaded = load_plan(CONFIGS / plan, overrides)
    first = _run(loaded, tmp_path / "first.h5")
    second = _run(load_plan(CONFIGS / plan, overrides), tmp_path / "second.h5")
    assert_same_file(first, second)
    with h5py.File(first, "r") as f:
        assert f["time"].shape[0] > 50


def test_rerun_in_another_folder_from_text(tmp_path):
    """The same plan text loaded from another folder (as a sweep worker does) and run
    into another file gives the same datasets."""
    text = (CONFIGS / "horizontal_well.yaml").read_text()
    one = tmp_path / "one"
    two = tmp_path / "two"
    one.mkdir()
    two.mkdir()
    a = _run(load_plan_text(text, CONFIGS, "horizontal_well.yaml", ["simulation.duration=1"]),
             one / "run.h5")
    b = _run(load_plan_text(text, CONFIGS, "horizontal_well.yaml", ["simulation.duration=1"]),
             two / "run.h5")
    assert_same_file(a, b)


# --------------------------------------------------------------------------- sweeps
STUDY = """\
description: determinism check, 4 cases of 1 s
base: {base}
grid:
  simulation.duration: [1]
  operation.surface_rpm: [40, 80]
  wellbore.1.friction.kinetic: [0.2, 0.3]
output: out
"""


def _sweep():
    from drillsim.sweep import load_study, read_summary, run_study

    return load_study, run_study, read_summary


def test_sweep_results_do_not_depend_on_the_workers(tmp_path):
    load_study, run_study, read_summary = _sweep()
    study_file = tmp_path / "study.yaml"
    study_file.write_text(STUDY.format(base=CONFIGS / "horizontal_well.yaml"))
    summaries = {}
    for workers in (1, 2):
        study = load_study(study_file, output=tmp_path / f"workers{workers}")
        assert len(study.cases) == 4
        summaries[workers] = Path(run_study(study, workers=workers))
    rows1, rows2 = (read_summary(summaries[w]) for w in (1, 2))
    assert [r["case"] for r in rows1] == [r["case"] for r in rows2]
    assert all(r["status"] == "ok" for r in rows1 + rows2), rows1 + rows2
    for r1, r2 in zip(rows1, rows2):
        for key in r1:
            if key in SUMMARY_TIMING:
                continue
            assert r1[key] == r2[key], f"{r1['case']}: {key} {r1[key]!r} != {r2[key]!r}"
    for r in rows1:
        files = [summaries[w].parent / f"{r['case']}.h5" for w in (1, 2)]
        assert all(f.is_file() for f in files), files
        assert_same_file(*files)
    # the summary's columns are the same too (header and order)
    with open(summaries[1]) as a, open(summaries[2]) as b:
        assert next(csv.reader(a)) == next(csv.reader(b))


def test_sweep_rerun_after_deleting_the_results_is_identical(tmp_path):
    """A study run, its output removed, run again: identical case files."""
    load_study, run_study, _ = _sweep()
    study_file = tmp_path / "study.yaml"
    study_file.write_text(STUDY.format(base=CONFIGS / "horizontal_well.yaml")
                          .replace("[40, 80]", "[60]").replace("[0.2, 0.3]", "[0.25]"))
    study = load_study(study_file, output=tmp_path / "a")
    first = Path(run_study(study, workers=1)).parent
    keep = tmp_path / "kept"
    shutil.copytree(first, keep)
    shutil.rmtree(first)
    Path(run_study(load_study(study_file, output=tmp_path / "a"), workers=1))
    for case in keep.glob("*.h5"):
        assert_same_file(case, first / case.name)
