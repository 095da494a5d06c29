"""Real data: friction fit on the Volve 15/9-F-9 A on-bottom drilling log with its survey.

The data stay in the shared field-data folder beside the repository (never copied in);
the test skips with the reason when it is absent. The plan configs/volve_f9a.yaml reads
the survey by a path relative to configs/; here it is pointed at the resolved folder with
--set, so DRILLSIM_SHARED_DIR works too. Numbers are recorded in docs/friction_tuning.md.
"Contains data from the Volve data village, made available by Equinor and the Volve
licence partners; drilling data via the USROP data set (Tunkiel et al.)."
"""

from __future__ import annotations

import json

import pytest
from tuning_helpers import CONFIGS, invoke, shared_fielddata

LOG = "volve_F9A_drilling_depth_0p5m.csv"
SURVEY = "volve_F9A_survey.csv"


@pytest.fixture(scope="module")
def volve():
    folder = shared_fielddata()
    if not (folder / LOG).is_file() or not (folder / SURVEY).is_file():
        pytest.skip(f"Volve F-9 A data not available in {folder} (set DRILLSIM_SHARED_DIR to "
                    "the folder holding fielddata/)")
    return folder / LOG, ["--set", f"trajectory.survey_file={folder / SURVEY}"]


def run(volve, *extra):
    log, survey = volve
    r = invoke(CONFIGS / "volve_f9a.yaml", log, "--mu-cased", "same", "--json", *survey, *extra)
    return json.loads(r.stdout)


def test_full_log_fit_is_physical(volve):
    d = run(volve)
    assert d["converged"], d["message"]
    assert 0.05 <= d["mu_open"] <= 0.6 and d["mu_cased"] == d["mu_open"]
    assert 0.0 < d["mu_open_stderr"] < 0.1
    # block weight: the log's hookload includes it ("about 920 kN at 491 m")
    assert 500e3 < d["block_weight"] < 900e3
    assert 0.0 < d["bit_torque_coefficient"] < 2.0
    # the slides (frozen rpm) and the frozen-logger gap at 844-900 m are left out
    assert d["n_dropped"] > 250 and any(k.startswith("stale") for k in d["dropped"])
    corr = d["correlation"]
    i, j = corr["parameters"].index("mu"), corr["parameters"].index("bit_torque_coefficient")
    assert corr["matrix"][i][j] < 0  # friction and bit torque trade off
    assert d["rms_residual"]["surface_torque"] < 1.5e3  # N m
    assert d["residual_lag1_autocorrelation"] > 0.3 and d["stderr_serial_factor"] > 1.5


def test_cross_validation_491_900_predicts_900_1206(volve):
    d = run(volve, "--depth-range", "491:900", "--validate-range", "900:1206")
    assert d["converged"]
    assert 0.05 <= d["mu_open"] <= 0.6
    v = d["validation"]
    assert v["depth_range"] == [900.0, 1206.0] and v["n_points"] > 500
    in_sample = d["rms_residual"]["surface_torque"]
    predicted = v["rms_residual"]["surface_torque"]
    assert 0 < in_sample < predicted < 3e3  # out of sample is worse, but not absurd
