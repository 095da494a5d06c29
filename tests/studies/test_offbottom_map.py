"""The off-bottom stick-slip map (docs/studies/offbottom_stick_slip.md) on two of its cases.

Runs the study's cases at 20 rpm with kinetic/static ratios 0.6 and 1.0 (90 s each, about
a second of simulation apiece) through the same sweep and table code as
`scripts/run_studies.py offbottom_stick_slip`, then checks that

- the committed table's numbers for those two cases are reproduced to the last digit it
  prints (tolerance: half a unit of that digit, plus 1e-9 for the last-bit difference of
  freshly compiled against cached kernels);
- the finding holds: at ratio 0.6 the bit stick-slips (stuck more than 10 % of the last
  45 s), at ratio 1.0 the bit, once broken off, never drops back to the stuck speed.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim.sweep import load_study, run_study

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "configs" / "studies" / "offbottom_stick_slip.yaml"
TABLE = ROOT / "docs" / "studies" / "offbottom_stick_slip.md"
RPM, RATIOS = 20.0, (0.6, 1.0)


def _load_script():
    spec = importlib.util.spec_from_file_location("run_studies",
                                                  ROOT / "scripts" / "run_studies.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


studies = _load_script()


def committed_row(rpm: float, ratio: float) -> list[str]:
    """The cells of the committed table's threshold-law row for (rpm, ratio)."""
    for line in TABLE.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "threshold" and cells[1] == f"{rpm:g}" and cells[2] == f"{ratio:.1f}":
            return cells
    raise AssertionError(f"no row for {rpm:g} rpm, ratio {ratio:.1f} in {TABLE}")


def numbers(cell: str) -> list[tuple[float, int]]:
    """The numbers of a cell ('0.0-116.3' holds two) with their printed decimals."""
    if cell == "-":
        return []
    parts = cell.split("-") if cell.count("-") == 1 and not cell.startswith("-") else [cell]
    return [(float(p), len(p.split(".")[1]) if "." in p else 0) for p in parts]


@pytest.fixture(scope="module")
def two_cases(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("offbottom")
    study = load_study(STUDY, output=out)
    keep = [i for i, case in enumerate(study.cases)
            if float(case.overrides["operation.surface_rpm"]) == RPM
            and studies.kinetic_static_ratio({"case": case.name, **case.overrides}) in RATIOS]
    assert len(keep) == len(RATIOS)
    reduced = dataclasses.replace(study, cases=[study.cases[i] for i in keep],
                                  case_origins=[study.case_origins[i] for i in keep])
    summary = Path(run_study(reduced, workers=1))
    rows = studies.offbottom_rows(summary)
    for row in rows.values():
        row["run_file"] = summary.parent / f"{row['case']}.h5"
    return rows


@pytest.mark.parametrize("ratio", RATIOS)
def test_committed_table_is_reproduced(two_cases, ratio):
    computed = [c.strip() for c in
                studies.offbottom_line(RPM, ratio, two_cases[(RPM, ratio)])
                .strip().strip("|").split("|")]
    committed = committed_row(RPM, ratio)
    assert len(computed) == len(committed)
    for mine, theirs in zip(computed[3:], committed[3:]):
        got, want = numbers(mine), numbers(theirs)
        assert len(got) == len(want), (mine, theirs)
        for (g, _), (w, decimals) in zip(got, want):
            assert abs(g - w) <= 0.5 * 10.0 ** -decimals + 1e-9, (mine, theirs)


def test_low_ratio_stick_slips(two_cases):
    row = two_cases[(RPM, 0.6)]
    assert float(row["bit_stuck_fraction"]) > 0.1
    assert float(row["stick_slip_severity"]) > 1.0


def test_no_drop_no_sticking_after_break_off(two_cases):
    row = two_cases[(RPM, 1.0)]
    assert float(row["bit_stuck_fraction"]) == 0.0
    assert float(row["stick_slip_severity"]) < 0.05
    # over the whole run: once the bit has broken off (reached half the surface speed; the
    # crossing of the stuck speed itself chatters for 0.1 s) it never slows to it again
    with h5py.File(row["run_file"], "r") as f:
        speed = np.abs(f["bit/angular_velocity"][:])
        stuck_speed = float(json.loads(f.attrs["resolved_parameters"])["bit_stuck_speed"])
    moving = np.flatnonzero(speed >= 0.5 * RPM * 2 * np.pi / 60)
    assert moving.size > 0
    assert np.all(speed[moving[0]:] >= stuck_speed)

