"""Lumped short components (`simulation.lump_short_components`, drillsim.lumping).

The lumped bundle must hold the same string (mass, inertia, weight, compliance in
series), keep the force points as nodes, take the step the segmentation sets, and give
the same modes and run statistics as the unlumped mesh of the same segment length to
the tolerances below (docs/verification/lumping.md has the full measurements against
fine meshes).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim import layout as L
from drillsim import simulation
from drillsim.config.loader import load_plan, load_plan_text
from drillsim.lumping import LUMP_FRACTION
from drillsim.modes import chain_frequencies
from drillsim.parameters.bit_rock import bha_mass
from drillsim.params import bundle_from_loaded, place_string
from drillsim.stability import model_step_limit
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"


def plan_of(seg: float, lump: bool, *more: str):
    return load_plan(HORIZONTAL, [f"simulation.segment_length={seg}",
                                  f"simulation.lump_short_components={str(lump).lower()}",
                                  *more])


def bundle_of(seg: float, lump: bool, *more: str):
    return bundle_from_loaded(plan_of(seg, lump, *more))[0]


def edited(*replacements: tuple[str, str]):
    text = HORIZONTAL.read_text()
    for old, new in replacements:
        assert old in text, f"test bug: {old!r} not in the plan"
        text = text.replace(old, new, 1)
    return load_plan_text(text)


def test_on_by_default_and_the_earlier_mesh_on_request():
    assert load_plan(HORIZONTAL).plan.simulation.lump_short_components is True
    default = bundle_from_loaded(load_plan(HORIZONTAL))[0]
    assert default.n == 95
    assert np.array_equal(default.k_axial, bundle_of(30, True).k_axial)
    # false: one segment per short component, the mesh of the earlier versions
    assert bundle_of(30, False).n == 97


@pytest.mark.parametrize("seg", [30.0, 10.0])
def test_the_same_string_lumped(seg):
    plain, lumped = bundle_of(seg, False), bundle_of(seg, True)
    # sums over the pieces: the totals are those of the unlumped string (rounding only)
    for name in ("mass", "mass_steel", "inertia", "weight_air", "weight_buoyed"):
        assert getattr(lumped, name).sum() == pytest.approx(getattr(plain, name).sum(),
                                                            rel=1e-12), name
    # springs in series: 1/k = sum l / (E A) over the whole chain is unchanged
    for name in ("k_axial", "k_torsion"):
        assert (1.0 / getattr(lumped, name)).sum() == pytest.approx(
            (1.0 / getattr(plain, name)).sum(), rel=1e-12), name
    assert lumped.md_bottom[-1] == plain.md_bottom[-1]  # the bit node is the last node
    assert lumped.md_top[0] == 0.0
    np.testing.assert_array_equal(lumped.md_top[1:], lumped.md_bottom[:-1])
    # the BHA mass of the bit contact's damping is the same
    assert bha_mass(lumped) == pytest.approx(bha_mass(plain), rel=1e-12)


def test_no_short_segment_and_the_force_points_keep_their_nodes():
    loaded = plan_of(30, True)
    lumped = bundle_from_loaded(loaded)[0]
    placed = {c.type: c for c in place_string(loaded.plan)}
    # the 6 m agitator, the 18 m collar and the 8 m motor have no segment of their own
    assert lumped.n == 95
    assert lumped.length.min() >= 0.5 * 30.0
    # the agitator's bottom stays a node, and its force is applied there
    model = simulation.prepare(loaded)
    node = model.agitator_node
    assert lumped.md_bottom[node] == pytest.approx(placed["agitator"].md_bottom, abs=1e-9)
    assert model.NP[L.NP_AG, node] == 1.0
    # the motor (the last tubular) keeps the last node, on which its rotor sits
    assert lumped.component_index[-1] == placed["mud_motor"].index
    assert model.motor


def test_a_stabiliser_keeps_its_node_and_its_blades_count_by_weight():
    loaded = edited(("length: 820,", "length: 818,"), ("  - {type: mud_motor,", "  - {type: stabilizer, length: 2, od: \"6.75 in\", "
                     "id: 0.0714, linear_mass: 150, blade_diameter: \"8.5 in\"}\n"
                     "  - {type: mud_motor,"),
                    ("segment_length: 30", "segment_length: 30\n  lump_short_components: true"))
    bundle = bundle_from_loaded(loaded)[0]
    stab = next(c for c in place_string(loaded.plan) if c.type == "stabilizer")
    i = int(np.flatnonzero(np.isclose(bundle.md_bottom, stab.md_bottom))[0])
    assert bundle.component_index[i] == stab.index
    # r_c = sum W_b r_c / sum W_b of the pieces: between the collar's and the blades'
    assert 0.0857 < bundle.contact_radius[i] < 0.108


def test_a_short_shock_tool_is_a_spring_in_series():
    k_st = 5.0e7
    tool = (f"  - {{type: shock_tool, length: 4, od: \"6.75 in\", id: 0.0714, linear_mass: 150, "
            f"stiffness: {k_st}}}\n  - {{type: mud_motor,")
    shorter = ("length: 820,", "length: 816,")
    plain = bundle_from_loaded(edited(shorter, ("  - {type: mud_motor,", tool), (
        "segment_length: 30", "segment_length: 30\n  lump_short_components: false")))[0]
    lumped = bundle_from_loaded(edited(shorter, ("  - {type: mud_motor,", tool)))[0]
    assert plain.n == 98 and lumped.n == 95
    assert (1.0 / lumped.k_axial).sum() == pytest.approx((1.0 / plain.k_axial).sum(), rel=1e-12)
    # the last segment holds collar, shock tool and motor: the tool's 1/k_st is in it
    assert 1.0 / lumped.k_axial[-1] > 1.0 / k_st


def test_the_step_is_set_by_the_segmentation():
    plain = model_step_limit(simulation.prepare(plan_of(30, False)))
    lumped = model_step_limit(simulation.prepare(plan_of(30, True)))
    # measured 1.62 ms -> 6.06 ms: the 6 m agitator and the 8 m motor no longer set it
    assert lumped.stable_time_step > 3.0 * plain.stable_time_step
    assert LUMP_FRACTION == 1.0


def _modes(bundle, plan, n=10):
    rig = plan.rig
    axial = chain_frequencies(np.concatenate([[rig.hook_mass], bundle.mass]),
                              np.concatenate([[rig.drill_line_stiffness], bundle.k_axial]), n)
    return axial, chain_frequencies(bundle.inertia, bundle.k_torsion, n)


@pytest.fixture(scope="module")
def fine_modes():
    loaded = plan_of(2, False)
    return _modes(bundle_from_loaded(loaded)[0], loaded.plan)


@pytest.mark.parametrize("seg, lumping_tol, fine_tol", [(30.0, 5e-4, 6.5e-3),
                                                        (10.0, 1e-4, 2e-3)])
def test_lowest_ten_modes(seg, lumping_tol, fine_tol, fine_modes):
    plan = plan_of(seg, True).plan
    ax_p, t_p = _modes(bundle_of(seg, False), plan)
    ax_l, t_l = _modes(bundle_of(seg, True), plan)
    # the lumping alone (against the unlumped mesh of the same L): measured 0.015 % axial,
    # 0.020 % torsional at 30 m, 0.003 % at 10 m
    np.testing.assert_allclose(ax_l, ax_p, rtol=lumping_tol)
    np.testing.assert_allclose(t_l, t_p, rtol=lumping_tol)
    # against the 2 m mesh: the node convention (a segment's mass at its bottom) makes
    # the string L/2 longer for its modes, -L / (2 x 2870 m) = -0.52 % at 30 m, lumped or
    # not (measured max 0.57 % axial, 0.48 % torsional lumped; 0.56 / 0.47 % unlumped)
    np.testing.assert_allclose(ax_l, fine_modes[0], rtol=fine_tol)
    np.testing.assert_allclose(t_l, fine_modes[1], rtol=fine_tol)


def _window_means(path: Path, start: float) -> dict:
    with h5py.File(path, "r") as f:
        keep = f["time"][:] >= start
        return {name: float(np.mean(f[name][:][keep]))
                for name in ("bit/angular_velocity", "surface/hookload", "surface/torque")}


def test_a_short_run_lumped_against_unlumped(tmp_path):
    means = {}
    for lump in (False, True):
        loaded = plan_of(30, lump, "operation.mode=rotating_off_bottom",
                         "simulation.duration=8")
        result = simulation.run(loaded, tmp_path / f"{lump}.h5")
        assert result.energy["relative_residual"] < 5e-3
        means[lump] = (_window_means(tmp_path / f"{lump}.h5", 5.0), result.dt)
    # the lumped run takes more than twice the step (capped by the agitator: 40 steps a
    # period), with the same means: measured within 0.01 % over 20-40 s (surface torque
    # 0.01 %); 0.3 % here for the short window
    assert means[True][1] > 2.0 * means[False][1]
    for name, value in means[False][0].items():
        assert means[True][0][name] == pytest.approx(value, rel=3e-3), name


def test_a_bad_value_is_refused_with_its_line(tmp_path):
    text = HORIZONTAL.read_text().replace("segment_length: 30",
                                          "segment_length: 30\n  lump_short_components: maybe")
    plan = tmp_path / "plan.yaml"
    plan.write_text(text)
    result = invoke_cli(["validate", plan], code=2)
    line = next(n for n, s in enumerate(text.splitlines(), 1) if "lump_short_components" in s)
    assert "lump_short_components" in result.stderr
    assert f"line {line}" in result.stderr
