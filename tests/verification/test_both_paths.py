"""The fixed step and LSODA agree on every bit model and every top drive (issue 12).

Both integrators now call the same force assembly (`drillsim.kernels.assembly`,
`wall_contact`, `drive_law`), so on a case without wall friction they solve the same
equations and differ only by their time schemes. Each case is a 600 m vertical string
(no wall contact in the soft-string model, hence no stick-slip at the wall) spun up
to 60 rpm over 0.2 s and run for 0.6 s, drilling at 20 kN on bottom; the fixed step
at its default dt (1.25 ms with a motor, 2 ms without), LSODA at rtol 1e-6.

What may differ, and so the tolerances (measured when written, in brackets):
* the fixed step is first order: O(h omega) phase errors of the torsional modes,
  about 1 % of the range of the bit speed, surface torque and quill speed over the
  whole history [<= 1.05 %, 0.42 %..1.35 % for the quill]; limit 3 %;
* its splitting lags by one step: the rock face moves at the ROP of the previous step,
  the mud-motor rotor is implicit against the housing speed at the start of the step
  (the rotor lags the housing by h x its acceleration, ~0.05 rad/s in the spin-up),
  the soft-torque low-pass holds the torque during the ramp where LSODA tracks it with
  a 0.1 ms lag. Means over the second half, relative to the fixed step's mean: bit
  speed and surface torque within 2 % [<= 0.99 %], quill speed 1 % [0.40 %], WOB and
  hookload 0.5 % [0.08 %], rotor speed relative to the housing 1 % [0.41 %], motor
  torque 4 % [1.6 %];
* the bit laws amplify a small bit-speed difference: TOB is velocity weakening
  (yigit) or regularised near zero speed (detournay), ROP = K_r WOB Omega is clipped
  at Omega <= 0 in the start-up stick: TOB within 4 % [1.8 %], ROP 6 % [3.2 %].
The motor's differential pressure is not compared: the rotor's one-step lag times
the leakage slope V_r R_leak / 2 pi (~1.5e6 Pa s/rad) is of the order of dp itself
during the spin-up (the fixed step reports dp at the start of the step).
"""

from __future__ import annotations

import numpy as np
import pytest

from drillsim import layout as L
from drillsim.config.loader import load_plan_text
from drillsim.simulation import prepare
from drillsim.solvers.fixed import FixedStepSolver
from drillsim.solvers.lsoda import LsodaSolver
from drillsim.stability import choose_step, model_step_limit

INTERVAL = 0.01  # s
DURATION = 0.6  # s

PLAN = """\
name: both paths
trajectory:
  survey: {{md: [0, 600], inclination: [0, 0], azimuth: [0, 0]}}
wellbore:
  - {{type: open, bottom_md: 600, diameter: "8.5 in"}}
string:
  - {{type: drill_pipe, length: 509.7, od: "5 in", id: "4.276 in", linear_mass: "21.9 lb/ft"}}
  - {{type: collar, length: {collar}, od: "6.5 in", id: "2.8125 in"}}
{motor}  - {{type: bit, diameter: "8.5 in"}}
bit_rock: {{model: {bit}}}
top_drive: {top_drive}
operation: {{mode: {mode}, surface_rpm: 60, ramp_time: 0.2, wob_setpoint: 20000,
            flow_rate: "400 gpm"}}
simulation: {{duration: 1, segment_length: 30}}
"""
MOTOR = '  - {type: mud_motor, length: 8, od: "6.75 in", id: 0.0714, linear_mass: 150}\n'
TOP_DRIVES = {
    "prescribed": "{model: prescribed}",
    "none": "{model: induction, control: none}",
    "pi": "{model: induction, control: pi}",
    "soft_torque": "{model: induction, control: soft_torque}",
}
BIT_MODELS = ("off_bottom", "yigit", "spring", "detournay")
CASES = ([(bit, motor, "prescribed") for bit in BIT_MODELS for motor in (False, True)]
         + [("yigit", motor, td) for motor in (False, True)
            for td in ("none", "pi", "soft_torque")])


def _model(bit: str, motor: bool, top_drive: str):
    text = PLAN.format(collar=82 if motor else 90, motor=MOTOR if motor else "",
                       bit="yigit" if bit == "off_bottom" else bit,
                       mode="rotating_off_bottom" if bit == "off_bottom" else "drilling",
                       top_drive=TOP_DRIVES[top_drive])
    return prepare(load_plan_text(text))


def _late_mean_difference(a: np.ndarray, b: np.ndarray) -> float:
    late = slice(len(a) // 2, None)
    return float(abs(np.mean(a[late]) - np.mean(b[late])) / abs(np.mean(a[late])))


@pytest.mark.parametrize("bit, motor, top_drive", CASES,
                         ids=[f"{b}-{'motor' if m else 'rotary'}-{t}" for b, m, t in CASES])
def test_fixed_step_and_lsoda_agree(bit, motor, top_drive):
    model = _model(bit, motor, top_drive)
    assert model.motor == motor and model.bit_model == bit
    dt, every = choose_step(None, model_step_limit(model), INTERVAL)
    samples = round(DURATION / INTERVAL)
    fixed = FixedStepSolver(model, dt, every).run_chunk(samples)
    lsoda = LsodaSolver(model, INTERVAL)
    smooth = lsoda.run_chunk(samples)
    assert fixed.status == 0 and smooth.status == 0, lsoda.message
    np.testing.assert_allclose(smooth.time, fixed.time, rtol=0, atol=1e-12)

    def history(ch):
        a, b = fixed.out[ch], smooth.out[ch]
        return float(np.max(np.abs(a - b)) / np.ptp(a))

    checks = {"bit speed": (L.O_BIT_OMEGA, 0.02), "surface torque": (L.O_SURF_TORQUE, 0.02)}
    worst = {name: history(ch) for name, (ch, _) in checks.items()}
    if top_drive != "prescribed":
        worst["quill speed"] = history(L.O_TD_OMEGA)
        checks["quill speed"] = (L.O_TD_OMEGA, 0.01)
    # whole histories, start-up included: the first-order phase error
    assert max(worst.values()) < 0.03, worst
    if bit != "off_bottom":
        checks.update({"WOB": (L.O_WOB, 0.005), "hookload": (L.O_HOOKLOAD, 0.005)})
        if bit != "spring":
            checks.update({"TOB": (L.O_TOB, 0.04), "ROP": (L.O_ROP, 0.06)})
    if motor:
        checks.update({"rotor speed": (L.O_ROTOR_REL, 0.01),
                       "motor torque": (L.O_MOTOR_TORQUE, 0.04)})
    for name, (ch, limit) in checks.items():
        got = _late_mean_difference(fixed.out[ch], smooth.out[ch])
        assert got < limit, f"{name}: means differ by {got:.2%} (limit {limit:.0%})"
