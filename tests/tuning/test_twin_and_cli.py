"""The synthetic twin (fielddata/, scripts/make_synthetic_twin.py) through the command
line: recovery of the known friction, the report, the plot, --confirm, and exit code 2
with a message that says what to fix for each kind of bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from tuning_helpers import CONFIGS, ROOT, TRUTH, TWIN_BROOM, TWIN_DRILL, TWIN_PLAN, invoke

JSON_KEYS = {"mu_cased", "mu_open", "mu_cased_stderr", "mu_open_stderr", "block_weight",
             "rms_residual", "n_points", "n_dropped", "correlation", "yaml_snippet"}


@pytest.fixture(scope="module")
def broom():
    return json.loads(invoke(TWIN_PLAN, TWIN_BROOM, "--json").stdout)


def test_twin_broomstick_recovers_the_known_friction(broom):
    d = broom
    assert JSON_KEYS <= set(d)
    assert d["converged"]
    for name in ("mu_cased", "mu_open"):
        err = d[name] - TRUTH[name]
        # the acceptance of the issue: within 0.01 of the truth ...
        assert abs(err) < 0.01, (name, d[name])
        # ... and the reported standard error covers it (2 sigma, 95 %); measured
        # z = -1.4 (mu_cased) and +1.2 (mu_open) for the committed twin
        assert abs(err) < 2.0 * d[f"{name}_stderr"], (name, err, d[f"{name}_stderr"])
    assert abs(d["block_weight"] - TRUTH["block_weight"]) < 2.0 * d["block_weight_stderr"] + 1e3
    # 2 % noise: RMS about 2 % of the mean hookload
    for c in ("pick_up_hookload", "slack_off_hookload", "rotating_hookload"):
        assert 0.012 < d["residuals"][c]["relative_rms"] < 0.03
    assert d["n_dropped"] == 0 and d["n_missing_values"] == 86 + 9
    assert d["n_points"] == 258 * 4 - 95


def test_twin_drilling_log_recovers_friction_and_nuisances():
    d = json.loads(invoke(TWIN_PLAN, TWIN_DRILL, "--json").stdout)
    assert d["converged"]
    assert d["kind"] == "drilling"
    # the 40 m slide (rpm 0) is left out
    assert d["dropped"] == {"not rotating (rpm < min)": 20}
    assert abs(d["mu_open"] - TRUTH["mu_open"]) < 0.01
    assert abs(d["mu_open"] - TRUTH["mu_open"]) < 2.5 * d["mu_open_stderr"]
    c = d["bit_torque_coefficient"]
    assert abs(c - TRUTH["bit_torque_coefficient"]) < 3 * d["bit_torque_coefficient_stderr"]
    assert abs(d["block_weight"] - TRUTH["block_weight"]) < 3e3
    assert abs(d["torque_offset"]) < 3 * d["torque_offset_stderr"]  # there is none
    assert {"block_weight", "bit_torque_coefficient"} <= set(d["fitted"])


def test_text_report_plot_and_confirm(tmp_path):
    fig = tmp_path / "broomstick.png"
    r = invoke(TWIN_PLAN, TWIN_BROOM, "--plot", fig, "--confirm", "--confirm-depths", "2")
    assert fig.stat().st_size > 20_000
    out = r.stdout
    for needle in ("mu_cased", "mu_open", "block weight", "pick-up hookload", "wellbore:",
                   "--confirm", "--set 'wellbore.0.friction="):
        assert needle in out
    d = json.loads(invoke(TWIN_PLAN, TWIN_BROOM, "--json", "--confirm",
                          "--confirm-depths", "1").stdout)
    rows = d["confirm"]
    assert {r["mode"] for r in rows} == {"pick_up", "slack_off", "rotating_off_bottom"}
    for row in rows:
        # the dynamic model at quasi-steady state matches the static one (MODEL.md 8.3,
        # V10): hookload within 1 %, torque within 2 % once the mud damping is added
        assert abs(row["hookload_relative_difference"]) < 0.01, row
        if "dynamic_torque" in row:
            assert abs(row["torque_difference_less_viscous"]) < 0.02 * row["static_torque"]


def test_drilling_log_plot_with_validation(tmp_path):
    fig = tmp_path / "log.png"
    d = json.loads(invoke(TWIN_PLAN, TWIN_DRILL, "--json", "--plot", fig, "--depth-range",
                          "1500:2400", "--validate-range", "2400:2870").stdout)
    assert fig.is_file()
    v = d["validation"]
    assert v["n_points"] > 0 and set(v["rms_residual"]) == {"hookload", "surface_torque"}
    # the model is right, so held-out errors are the noise level too
    assert v["rms_residual"]["surface_torque"] < 2.0 * d["rms_residual"]["surface_torque"]


def test_fixed_and_tied_friction():
    d = json.loads(invoke(TWIN_PLAN, TWIN_BROOM, "--json", "--mu-cased", "0.18").stdout)
    assert d["fitted"] == ["mu_open", "block_weight"] and d["held"]["mu_cased"] == 0.18
    assert d["mu_cased_stderr"] is None
    d = json.loads(invoke(TWIN_PLAN, TWIN_BROOM, "--json", "--mu-cased", "same").stdout)
    assert d["mu_tied"] and d["mu_cased"] == d["mu_open"]
    d = json.loads(invoke(TWIN_PLAN, TWIN_BROOM, "--json", "--block-weight", "300 kN",
                          "--loss", "linear").stdout)
    assert "block_weight" not in d["fitted"] and abs(d["mu_open"] - 0.28) < 0.01


def test_twin_files_are_what_the_script_makes():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_synthetic_twin.py"),
                        "--check"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


# --------------------------------------------------------------------------- bad input
def _file(tmp_path, text, name="f.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def err(*args):
    r = invoke(*args, code=2)
    assert r.stderr.startswith("drillsim: ")
    return r.stderr


def test_missing_required_columns_are_named(tmp_path):
    p = _file(tmp_path, "bit_depth_m,flow_gpm\n1000,300\n")
    e = err(TWIN_PLAN, p)
    assert "Columns found: bit_depth_m, flow_gpm" in e
    assert "pick_up_hookload_kN" in e and "surface_torque_kNm" in e and "--column" in e
    p = _file(tmp_path, "md_m,surface_torque_kNm\n1000,3\n")
    e = err(TWIN_PLAN, p)
    assert "need the weight on bit" in e and "wob_kN" in e and "md_m, surface_torque_kNm" in e
    p = _file(tmp_path, "flow_gpm,pick_up_hookload_kN\n300,300\n")
    assert "no depth column" in err(TWIN_PLAN, p)


def test_unknown_units(tmp_path):
    p = _file(tmp_path, "bit_depth_m,pick_up_hookload_tonnes\n1000,30\n")
    e = err(TWIN_PLAN, p)
    assert "unknown unit 'tonnes'" in e and "kN" in e
    p = _file(tmp_path, "bit_depth_m,X\n1000,30\n")
    assert "unknown unit 'parsec'" in err(TWIN_PLAN, p, "--column", "pick_up_hookload=X:parsec")
    assert "unknown unit 'm'" in err(TWIN_PLAN, p, "--column", "pick_up_hookload=X:m")


def test_non_numeric_values(tmp_path):
    p = _file(tmp_path, "bit_depth_m,pick_up_hookload_kN\n1000,300\n1010,3O1\n")
    e = err(TWIN_PLAN, p)
    assert "line 3" in e and "'3O1' is not a number" in e


def test_depth_beyond_the_hole(tmp_path):
    p = _file(tmp_path, TWIN_BROOM.read_text() + "2900.0,810,530,680,8.9\n")
    e = err(TWIN_PLAN, p)
    assert "line 260" in e and "below the hole depth 2870" in e and "--depth-range" in e
    # leaving the row out is the fix it suggests
    invoke(TWIN_PLAN, p, "--depth-range", ":2870", "--json")


def test_depth_beyond_the_survey(tmp_path):
    # a loaded plan's trajectory always reaches its hole depth (the loader checks it), so
    # the survey check is exercised on a trajectory that ends short
    from drillsim.config.loader import load_plan
    from drillsim.errors import FieldDataError
    from drillsim.fielddata import read_field_data
    from drillsim.trajectory import Trajectory
    from drillsim.tuning import check_depths, select_observations

    p = _file(tmp_path, "bit_depth_m,pick_up_hookload_kN\n1000,300\n2500,800\n")
    obs = select_observations(read_field_data(p))
    plan = load_plan(TWIN_PLAN).plan
    short = Trajectory([0, 1100, 2400], [0, 0, 60], [0, 0, 0])
    with pytest.raises(FieldDataError, match="beyond the end of the trajectory"):
        check_depths(obs, plan, short, p)


def test_too_few_points(tmp_path):
    p = _file(tmp_path, "bit_depth_m,pick_up_hookload_kN\n1000,300\n2500,800\n")
    assert "cannot determine 3 parameters" in err(TWIN_PLAN, p)


def test_no_usable_rows(tmp_path):
    p = _file(tmp_path, "bit_depth_m,pick_up_hookload_kN\n1000,\n1010,NA\n")
    e = err(TWIN_PLAN, p)
    assert "no usable rows: 2 read" in e and "missing value: 2" in e
    p = _file(tmp_path, "md_m,hookload_kN,wob_kN,surface_rpm\n2000,500,50,0\n2002,500,50,0\n")
    e = err(TWIN_PLAN, p)
    assert "not rotating" in e and "--min-rpm" in e
    p = _file(tmp_path, "bit_depth_m,pick_up_hookload_kN\n")
    assert "no usable rows: 0 read" in err(TWIN_PLAN, p)


def test_las_without_depth_curve(tmp_path):
    las = _file(tmp_path, """~Version
 VERS.   2.0 :
 WRAP.   NO  :
~Well
 NULL.  -999.25 :
~Curve
 TIME.s      : time
 HKLD.kN     : hookload
~A
 0.0  300.0
 1.0  301.0
""", name="time.las")
    e = err(TWIN_PLAN, las, "--column", "pick_up_hookload=HKLD")
    assert "no depth curve" in e and "TIME" in e


def test_las_broomstick_runs(tmp_path):
    rows = [line.split(",") for line in TWIN_BROOM.read_text().splitlines()[1:]]
    body = "\n".join(" ".join(c if c else "-999.25" for c in r) for r in rows)
    las = _file(tmp_path, f"""~Version
 VERS.   2.0 :
 WRAP.   NO  :
~Well
 NULL.  -999.25 :
~Curve
 BDEP.m       : bit depth
 PUW.kN       : pick-up weight
 SOW.kN       : slack-off weight
 ROTW.kN      : rotating weight
 OBT.kN.m     : off-bottom torque
~A
{body}
""", name="twin.las")
    d = json.loads(invoke(TWIN_PLAN, las, "--json", "--column", "pick_up_hookload=PUW",
                          "--column", "slack_off_hookload=SOW", "--column",
                          "rotating_hookload=ROTW", "--column",
                          "off_bottom_torque=OBT:kN*m").stdout)
    assert abs(d["mu_open"] - 0.28) < 0.01 and d["n_missing_values"] == 95


def test_bad_options(tmp_path):
    assert "expected LO:HI" in err(TWIN_PLAN, TWIN_BROOM, "--depth-range", "100")
    assert "'fit', 'same'" in err(TWIN_PLAN, TWIN_BROOM, "--mu-cased", "lots")
    assert "use 'huber' or 'linear'" in err(TWIN_PLAN, TWIN_BROOM, "--loss", "l1")
    assert "does not exist" in err(TWIN_PLAN, TWIN_BROOM, "--plot", tmp_path / "no" / "f.png")
    assert "not found" in err(TWIN_PLAN, tmp_path / "none.csv")
    assert "unknown channel" in err(TWIN_PLAN, TWIN_BROOM, "--channels", "torque")
    assert "plan file not found" in err(CONFIGS / "none.yaml", TWIN_BROOM)
