"""Issue 18.8 and 18.9: the -999.25 null however written (and under another declared
LAS NULL) is missing, not -999 kN; a fit that the data cannot determine refuses or
warns (drillsim/fielddata.py, drillsim/tuning/fit.py).

Before: `-999.2500` was read as -999 kN and moved the fitted friction of the twin log
with no word; one broomstick row gave mu with a standard error of 1e-16; all-zero
hookloads gave a block weight of -295 kN.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drillsim import api
from drillsim.errors import FieldDataError
from drillsim.fielddata import read_field_data
from tests.hardening.conftest import CONFIGS, FIELDDATA

TWIN = CONFIGS / "twin_well.yaml"
BROOM = FIELDDATA / "twin_broomstick.csv"
DRILL = FIELDDATA / "twin_drilling_log.csv"


def _with_cells(tmp_path, name: str, every: int, text: str):
    """The drilling log with the hookload of every `every`-th data row replaced."""
    lines = DRILL.read_text().splitlines()
    out = [lines[0]]
    for i, line in enumerate(lines[1:]):
        cells = line.split(",")
        if i % every == 3:
            cells[1] = text
        out.append(",".join(cells))
    path = tmp_path / name
    path.write_text("\n".join(out) + "\n")
    return path


@pytest.mark.parametrize("written", ["-999.2500", "-9.9925E+02", "-999.25000", " -999.25 "])
def test_the_null_however_written_is_missing(tmp_path, written):
    path = _with_cells(tmp_path, "nulls.csv", 10, written)
    data = read_field_data(path)
    hook = data.values["hookload"]
    assert np.isnan(hook[3]) and np.isnan(hook[13])
    assert np.nanmin(hook) > 0  # no -999 kN anywhere


def test_a_fit_with_written_nulls_equals_the_fit_with_empty_cells(tmp_path):
    nulls = api.tune_friction(TWIN, _with_cells(tmp_path, "nulls.csv", 10, "-999.2500"))
    empty = api.tune_friction(TWIN, _with_cells(tmp_path, "empty.csv", 10, ""))
    assert nulls["mu_open"] == empty["mu_open"]
    assert nulls["mu_cased"] == empty["mu_cased"]
    assert nulls["n_missing_values"] == empty["n_missing_values"] > 0


def test_las_standard_null_under_another_declared_null(tmp_path):
    text = ("~Version\n VERS. 2.0 : CWLS LOG ASCII STANDARD\n WRAP. NO : one line per step\n"
            "~Well\n STRT.M 1000 : start\n STOP.M 1002 : stop\n STEP.M 1 : step\n"
            " NULL. -9999 : null value\n WELL. W : well\n~Curve\n DEPT.M : depth\n"
            " HKLD.kN : hookload\n~A\n1000 500.0\n1001 -999.2500\n1002 -9999\n")
    path = tmp_path / "log.las"
    path.write_text(text)
    hook = read_field_data(path).values["hookload"]
    assert hook[0] == pytest.approx(500e3)
    assert math.isnan(hook[1]) and math.isnan(hook[2])


# --------------------------------------------------------------------------- fits
def _broom_rows(tmp_path, name: str, rows: list[str], header: str | None = None):
    lines = BROOM.read_text().splitlines()
    path = tmp_path / name
    path.write_text("\n".join([header or lines[0], *rows]) + "\n")
    return path, lines


def test_one_row_warns_and_reports_no_standard_error(tmp_path):
    lines = BROOM.read_text().splitlines()
    path, _ = _broom_rows(tmp_path, "one.csv", [lines[-1]])
    report = api.tune_friction(TWIN, path)
    assert any("standard errors are not determined" in w for w in report["warnings"])
    for name in report["fitted"]:
        assert report[f"{name}_stderr"] is None or math.isnan(report[f"{name}_stderr"])


def test_all_zero_hookloads_are_refused(tmp_path):
    lines = BROOM.read_text().splitlines()
    zero = [",".join([row.split(",")[0]] + ["0"] * 4) for row in lines[1:]]
    path, _ = _broom_rows(tmp_path, "zero.csv", zero)
    with pytest.raises(FieldDataError, match="zero or negative at all"):
        api.tune_friction(TWIN, path)


def test_a_negative_block_weight_warns(tmp_path):
    """Hookloads a thousand times too small (N written where kN is declared): positive,
    but less than the string weighs, so only a negative block weight fits them."""
    lines = BROOM.read_text().splitlines()
    rows = []
    for row in lines[1:]:
        cells = row.split(",")
        rows.append(",".join([cells[0]] + [f"{float(c) / 1000:.6f}" if c else "" for c in cells[1:4]]
                             + [cells[4]]))
    path, _ = _broom_rows(tmp_path, "small.csv", rows)
    report = api.tune_friction(TWIN, path, mu_cased="same")
    assert report["block_weight"] < 0
    assert any("block_weight" in w and "negative" in w for w in report["warnings"])


def test_a_singular_design_is_refused(tmp_path):
    """Three copies of one deep row, pick-up hookload only, one friction factor and the
    block weight: each row moves both the same way, so they cannot be told apart."""
    lines = BROOM.read_text().splitlines()
    depth, pick_up = lines[-1].split(",")[:2]
    path, _ = _broom_rows(tmp_path, "same.csv", [f"{depth},{pick_up}"] * 3,
                          header="bit_depth_m,pick_up_hookload_kN")
    with pytest.raises(FieldDataError, match="singular design"):
        api.tune_friction(TWIN, path, mu_cased="same")
