"""The forward model of the fit: the string at each bit depth and the batch kernels,
checked against drillsim.torque_drag (the verified static soft-string model)."""

from __future__ import annotations

import numpy as np
import pytest
from tuning_helpers import TWIN_PLAN

from drillsim import tuning
from drillsim.config.loader import load_plan
from drillsim.fielddata import read_field_data
from drillsim.params import place_string
from drillsim.torque_drag import torque_drag
from drillsim.trajectory import trajectory_from_config


@pytest.fixture(scope="module")
def twin():
    loaded = load_plan(TWIN_PLAN)
    return loaded.plan, trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)


@pytest.mark.parametrize("depth", [40.0, 700.0, 1990.0, 2870.0, 3100.0])
def test_pipe_added_or_removed_at_the_top(twin, depth):
    plan, _ = twin
    p = tuning.string_at_depth(plan, depth)
    lengths = [float(c.length) for c in p.string]
    # the bottom of the string is the plan's, from the bit up
    full = [float(c.length) for c in plan.string]
    k = len(lengths)
    assert lengths[1:] == full[len(full) - k + 1:]
    assert [c.type for c in p.string] == [c.type for c in plan.string][len(full) - k:]
    comps = place_string(p, depth)
    assert comps[0].md_top == 0.0 and comps[-1].md_bottom == pytest.approx(depth)


def test_shallower_than_the_bit_is_refused(twin):
    plan, _ = twin
    with pytest.raises(ValueError, match="no pipe above the bit"):
        tuning.string_at_depth(plan, 0.2)


def test_batch_kernels_match_torque_drag(twin):
    plan, traj = twin
    depths = np.array([500.0, 1250.0, 1500.0, 2200.0, 2870.0])
    ds = tuning.DepthSet(plan, traj, depths)
    idx = np.arange(depths.size)
    wob = np.array([0.0, 20e3, 60e3, 100e3, 0.0])
    mu_c, mu_o = 0.17, 0.31
    pu = ds.trip(idx, -wob, mu_c, mu_o, +1.0)
    so = ds.trip(idx, -wob, mu_c, mu_o, -1.0)
    T_rot, A_c, A_o = ds.rotating(idx, -wob)
    for k, b in enumerate(ds.bundles):
        mu = np.where(b.cased > 0.5, mu_c, mu_o)
        td = torque_drag(b, wob=wob[k], mu=mu)
        assert pu[k] == pytest.approx(td.pick_up_hookload, rel=1e-12)
        assert so[k] == pytest.approx(td.slack_off_hookload, rel=1e-12)
        assert T_rot[k] == pytest.approx(td.rotating_hookload, rel=1e-12)
        assert mu_c * A_c[k] + mu_o * A_o[k] == pytest.approx(td.off_bottom_torque, rel=1e-10,
                                                                abs=1e-9)


def _csv(tmp_path, plan_text, rows):
    (tmp_path / "plan.yaml").write_text(plan_text)
    p = tmp_path / "field.csv"
    p.write_text("bit_depth_m,pick_up_hookload_kN,slack_off_hookload_kN,rotating_hookload_kN\n"
                 + "\n".join(rows) + "\n")
    return tmp_path / "plan.yaml", p


OPEN_ONLY = """
name: open hole only
trajectory: {survey: {md: [0, 500, 1400, 3000], inclination: [0, 0, 60, 60], azimuth: [0, 0, 0, 0]}}
wellbore:
  - {type: open, bottom_md: 3000, diameter: "8.5 in", friction: {static: 0.36, kinetic: 0.3}}
string:
  - {type: drill_pipe, length: 2900, od: "5 in", id: "4.276 in", linear_mass: 32.6}
  - {type: collar, length: 90, od: "6.5 in", id: "2.8125 in"}
  - {type: bit, diameter: "8.5 in"}
operation: {mode: pick_up}
"""


def _synthetic(plan, traj, depths, mu_c, mu_o, block):
    rows = []
    for d in depths:
        b = tuning.bundle_at_depth(plan, traj, d)
        mu = np.where(b.cased > 0.5, mu_c, mu_o)
        td = torque_drag(b, mu=mu, block_weight=block)
        rows.append(f"{d},{td.pick_up_hookload / 1e3},{td.slack_off_hookload / 1e3},"
                    f"{td.rotating_hookload / 1e3}")
    return rows


def test_plan_without_cased_hole_fits_mu_open_alone(tmp_path):
    from drillsim.config.loader import load_plan_text

    loaded = load_plan_text(OPEN_ONLY)
    traj = trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)
    rows = _synthetic(loaded.plan, traj, np.arange(800, 3000, 50.0), 0.0, 0.23, 250e3)
    _, csv = _csv(tmp_path, OPEN_ONLY, rows)
    out = tuning.tune(loaded.plan, traj, read_field_data(csv))
    d = tuning.result_dict(out)
    assert out.fit.names == ["mu_open", "block_weight"]
    assert d["mu_cased"] is None and d["mu_cased_stderr"] is None
    assert d["mu_open"] == pytest.approx(0.23, abs=1e-6)  # noise-free data
    assert d["block_weight"] == pytest.approx(250e3, rel=1e-6)


def test_casing_in_the_vertical_only_is_held_with_a_warning(tmp_path):
    from drillsim.config.loader import load_plan_text

    text = OPEN_ONLY.replace(
        '  - {type: open, bottom_md: 3000',
        '  - {type: cased, bottom_md: 450, inner_diameter: "8.835 in"}\n'
        '  - {type: open, bottom_md: 3000')
    loaded = load_plan_text(text)
    traj = trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)
    rows = _synthetic(loaded.plan, traj, np.arange(800, 3000, 50.0), 0.2, 0.27, 0.0)
    _, csv = _csv(tmp_path, text, rows)
    out = tuning.tune(loaded.plan, traj, read_field_data(csv))
    assert "mu_cased" not in out.fit.names and "mu_cased" in out.fit.fixed
    assert any("mu_cased cannot be resolved" in w for w in out.fit.warnings)
    assert out.fit.values["mu_open"] == pytest.approx(0.27, abs=1e-6)
