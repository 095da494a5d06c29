"""On-bottom machinery in full runs of the shipped plans (MODEL.md 4, 5, 7, 12).

* drilling with the autodriller and the mud motor (configs/horizontal_well.yaml);
* the agitator while sliding (MODEL.md 12, paper Sec. 8: low frequency and high
  amplitude transfer weight best);
* points of the stick-slip map (configs/studies/stick_slip_map.yaml: rotary PDC
  drilling, pi against soft_torque);
* the Detournay bit model.

Every metric is the `drillsim summary` one (drillsim.summary.summarize, default window:
the last half of the run). A run takes ~0.3-1 s after the kernels are compiled.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from drillsim.config.loader import load_plan
from drillsim.simulation import run
from drillsim.summary import summarize

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
ROTARY = ROOT / "configs" / "horizontal_well_rotary.yaml"
RPM = 2.0 * math.pi / 60.0


@pytest.fixture(scope="module")
def simulate(tmp_path_factory):
    """simulate(plan, *overrides) -> (summary, loaded plan); each distinct run once."""
    folder = tmp_path_factory.mktemp("drilling")
    cache: dict = {}

    def go(plan: Path, *overrides: str):
        key = (str(plan), overrides)
        if key not in cache:
            loaded = load_plan(plan, list(overrides))
            out = folder / f"run{len(cache)}.h5"
            result = run(loaded, out, overwrite=True)
            assert result.complete
            cache[key] = (summarize(out), loaded)
        return cache[key]

    return go


# --------------------------------------------------------------------------- drilling
def _drilling(simulate):
    return simulate(HORIZONTAL, "operation.mode=drilling", "simulation.duration=60")


def test_plan_is_the_briefed_case(simulate):
    _, loaded = _drilling(simulate)
    op = loaded.plan.operation
    assert (op.surface_rpm, op.wob_setpoint) == (60.0, 60e3)
    assert any(c.type == "mud_motor" for c in loaded.plan.string)


def test_autodriller_holds_the_surface_wob(simulate):
    """The autodriller's PI loop on the surface WOB (off-bottom hookload - hookload):
    mean over 30-60 s within 5 % of the 60 kN set point (brief). Measured: 59.96 kN."""
    s, loaded = _drilling(simulate)
    assert s["surface_wob_mean"] == pytest.approx(loaded.plan.operation.wob_setpoint, rel=0.05)


def test_downhole_wob_follows(simulate):
    """The bit sees the surface WOB less the drag of the lateral while the string slides
    down: within 10 % of the set point (brief). Measured: 58.69 kN (ratio 0.979)."""
    s, loaded = _drilling(simulate)
    assert s["wob_mean"] == pytest.approx(loaded.plan.operation.wob_setpoint, rel=0.10)
    assert s["bounce_fraction"] == 0.0


def test_rop_follows_the_rop_law(simulate):
    """ROP = K_r WOB Omega_bit (MODEL.md 4), K_r from bit_rock.rop_coefficient: mean ROP
    within 10 % of K_r * mean WOB * mean bit speed (brief; the product of means differs
    from the mean of the product by the WOB-speed covariance only). Measured: 5.575e-3
    m/s against 5.629e-3 (-1.0 %); bit at 155 rpm (60 rpm string + motor)."""
    s, loaded = _drilling(simulate)
    k_r = loaded.plan.bit_rock.rop_coefficient
    assert k_r == 5.9e-9
    expected = k_r * s["wob_mean"] * s["bit_rpm_mean"] * RPM
    assert s["rop_mean"] > 0
    assert s["rop_mean"] == pytest.approx(expected, rel=0.10)


# --------------------------------------------------------------------------- agitator
SLIDING = ("operation.mode=sliding", "operation.wob_setpoint=60 kN", "simulation.duration=40")


def _agitator(simulate, amplitude_kn: float, frequency_hz: float):
    s, _ = simulate(HORIZONTAL, *SLIDING, f"string.agitator.force_amplitude={amplitude_kn} kN",
                    f"string.agitator.frequency={frequency_hz}")
    return s


def test_agitator_improves_weight_transfer_while_sliding(simulate):
    """Sliding (top drive locked), the autodriller at 60 kN: the axial friction of the
    lateral holds most of the weight back. 40 kN at 5 Hz must transfer >= 1.5x the weight
    of the same run with the agitator amplitude 0 (brief). Measured: ratio 0.343 against
    0.125 (2.73x), WOB 20.6 kN against 7.5 kN."""
    without = _agitator(simulate, 0, 5)
    with_ag = _agitator(simulate, 40, 5)
    for s in (without, with_ag):
        # the autodriller holds the surface WOB in both: the ratio compares like with like
        assert s["surface_wob_mean"] == pytest.approx(60e3, rel=0.01)
    assert with_ag["weight_transfer_ratio"] >= 1.5 * without["weight_transfer_ratio"]


def test_low_frequency_high_amplitude_beats_equal_pulse_power(simulate):
    """MODEL.md 7.3 / 12: at equal pulse power (F_a^2 f = 8000 kN^2 Hz) 40 kN at 5 Hz
    transfers more weight than 20 kN at 20 Hz (brief). Measured: 0.343 against 0.174."""
    low = _agitator(simulate, 40, 5)
    high = _agitator(simulate, 20, 20)
    assert 40**2 * 5 == 20**2 * 20
    assert low["weight_transfer_ratio"] > high["weight_transfer_ratio"]


# --------------------------------------------------------------------------- stick-slip map
def _map_point(simulate, control: str, rpm: float, wob_kn: float):
    s, _ = simulate(ROTARY, f"top_drive.control={control}", "operation.ramp_time=5",
                    "simulation.duration=40", f"operation.surface_rpm={rpm}",
                    f"operation.wob_setpoint={wob_kn} kN")
    return s


def test_low_speed_high_wob_sticks(simulate):
    """The 2012 finding: low bit speed and high WOB give bit stick-slip with the
    velocity-weakening PDC law. 40 rpm, 120 kN, pi: severity > 0.8 with the bit stuck part
    of the time (brief). Measured: severity 2.43, stuck 76 % of the window."""
    s = _map_point(simulate, "pi", 40, 120)
    assert s["stick_slip_severity"] > 0.8
    assert s["bit_stuck_fraction"] > 0.0


def test_high_speed_low_wob_is_smooth(simulate):
    """120 rpm, 60 kN, pi: severity < 0.3 (brief). Measured: 0.060, never stuck."""
    s = _map_point(simulate, "pi", 120, 60)
    assert s["stick_slip_severity"] < 0.3


@pytest.mark.parametrize("rpm, wob_kn", [(40, 60), (120, 120)])
def test_soft_torque_lowers_severity(simulate, rpm, wob_kn):
    """soft_torque against pi at the same point (brief). Measured: (40 rpm, 60 kN) 0.765
    against 1.253; (120 rpm, 120 kN) 0.037 against 1.219."""
    stiff = _map_point(simulate, "pi", rpm, wob_kn)
    soft = _map_point(simulate, "soft_torque", rpm, wob_kn)
    assert soft["stick_slip_severity"] < stiff["stick_slip_severity"]


# --------------------------------------------------------------------------- detournay
def test_detournay_bit_drills(simulate):
    """bit_rock.model = detournay (depth-of-cut law) on the rotary plan: the run completes
    and drills. Measured (20 s): ROP 3.8e-3 m/s (13.7 m/h), WOB 57.2 kN, bit 61.8 rpm."""
    s, loaded = simulate(ROTARY, "bit_rock.model=detournay", "simulation.duration=20")
    assert loaded.plan.bit_rock.model == "detournay"
    assert s["complete"]
    assert s["rop_mean"] > 0.0
    assert s["wob_mean"] > 0.0
    assert s["bit_rpm_mean"] > 0.0
