"""Plans and helpers for the dynamic-string verification (tests/verification/test_dynamics.py).

The plans are inline YAML read through `drillsim.config.loader.load_plan_text`, so
every test goes through the same loader, bundle and model assembly as a user's run.

* `HORIZONTAL_WELL`: the MODEL.md 9 horizontal well of configs/horizontal_well.yaml
  (vertical to 1100 m, 10 deg/30 m build to 90 deg, lateral to 2870 m; 4-1/2 in DP
  27.4 kg/m with 6-1/4 in tool joints, HWDP above the KOP; 8-3/4 in hole) with the
  agitator and the mud motor taken out (a plain collar instead of MWD + motor), so the
  bit is driven by the string and nothing but the drawworks and the top drive puts
  work in. Its damping values are written out (the defaults at the time of writing).
* `LATERAL`: a uniform 4-1/2 in pipe lying in a straight horizontal hole from the
  surface (MODEL.md V9 "uniform lateral"): N = W_b on every segment, no capstan.
* `VERTICAL`: a uniform 4-1/2 in pipe in a straight vertical hole, friction, mud and
  material damping off, for the free-vibration checks (V6, V7).

The top drive is always `prescribed` (the quill follows the ramped set speed exactly):
that is the torsional "fixed top" of the modal checks and keeps the static torque
comparisons free of motor slip.
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.config.loader import load_plan_text
from drillsim.simulation import energy_audit, make_solver, prepare

HORIZONTAL_WELL = """
name: horizontal well without agitator and motor (MODEL.md 9)
trajectory:
  sections:
    - {vertical: 1100}
    - {build: {rate: "10 deg/30m", to_inclination: 90}}
    - {hold: 1500}
wellbore:
  - {type: cased, bottom_md: 1100, inner_diameter: "8.835 in", friction: {static: 0.24, kinetic: 0.20}}
  - {type: open, bottom_md: 2870, diameter: "8.75 in", friction: {static: 0.30, kinetic: 0.25}}
fluid: {density: "9.6 ppg", viscosity: "20 cP"}
string:
  - {type: drill_pipe, length: 820, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: hwdp, length: 280, od: "4.5 in", id: 0.0714, linear_mass: 62.5}
  - {type: drill_pipe, length: 1743.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: collar, name: MWD / NMDC + collar in place of the motor, length: 26, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
bit_rock: {model: yigit}
top_drive: {model: prescribed}
operation:
  mode: rotating_off_bottom
  surface_rpm: 60
simulation:
  duration: 20
  segment_length: 30
  # the damping defaults when these tests were written, pinned so that the measured
  # numbers quoted in test_dynamics.py stay valid if the defaults move
  material_damping_ratio: 0.03
  axial_damping_per_length: 2.0
  torsional_damping_per_length: 0.05
"""

LATERAL = """
name: uniform horizontal pipe (MODEL.md V9)
trajectory:
  survey: {md: [0, 1000], inclination: [90, 90], azimuth: [0, 0]}
wellbore:
  - {type: open, bottom_md: 1000, diameter: "8.75 in", friction: {static: 0.30, kinetic: 0.25}}
string:
  - {type: drill_pipe, length: 999.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: bit, diameter: "8.75 in"}
top_drive: {model: prescribed}
operation: {mode: pick_up, surface_rpm: 0, trip_speed: 0.02}
"""

VERTICAL = """
name: uniform vertical pipe, undamped and frictionless (MODEL.md V6, V7)
trajectory:
  survey: {md: [0, 1000], inclination: [0, 0], azimuth: [0, 0]}
wellbore:
  - {type: open, bottom_md: 1000, diameter: "8.75 in", friction: {static: 0, kinetic: 0}}
string:
  - {type: drill_pipe, length: 999.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4}
  - {type: bit, diameter: "8.75 in"}
top_drive: {model: prescribed}
rig: {hook_mass: 100, drill_line_stiffness: 1.0e9, drill_line_damping_ratio: 0}
operation: {mode: rotating_off_bottom, surface_rpm: 10, ramp_time: 0}
simulation:
  material_damping_ratio: 0
  axial_damping_per_length: 0
  torsional_damping_per_length: 0
  output: {interval: 0.005}
"""

# friction off in both wellbore sections of HORIZONTAL_WELL
FRICTION_OFF = [
    "wellbore.0.friction.static=0", "wellbore.0.friction.kinetic=0",
    "wellbore.1.friction.static=0", "wellbore.1.friction.kinetic=0",
]


def load(text: str, *overrides: str):
    """LoadedPlan of an inline plan with ``PATH=VALUE`` overrides."""
    return load_plan_text(text, source_name="<test plan>", overrides=list(overrides))


def model_of(text: str, *overrides: str):
    return prepare(load(text, *overrides))


class Run:
    """A fixed-step run of a model: samples from t = 0 (the static state) to `duration`.

    Attributes: time (m,), out (N_OUT, m), onode (N_ONODE, m, n), energy (m, N_E + 1)
    with row 0 the initial state; model; solver; status of the last chunk.
    """

    def __init__(self, model, duration: float, solver=None):
        self.model = model
        self.solver = solver if solver is not None else make_solver(model)[0]
        first = self.solver.initial_sample()
        chunk = self.solver.run_chunk(round(duration / self.solver.sample_interval))
        self.status = chunk.status
        self.time = np.concatenate([first.time, chunk.time])
        self.out = np.concatenate([first.out, chunk.out], axis=1)
        self.onode = np.concatenate([first.onode, chunk.onode], axis=1)
        self.energy = np.concatenate([first.energy, chunk.energy], axis=0)

    def window(self, t0: float, t1: float | None = None) -> np.ndarray:
        """Boolean mask of the samples with t0 < t <= t1."""
        t1 = self.time[-1] if t1 is None else t1
        return (self.time > t0) & (self.time <= t1 + 1e-12)

    def mean(self, channel: int, t0: float, t1: float | None = None) -> float:
        return float(self.out[channel, self.window(t0, t1)].mean())

    def std(self, channel: int, t0: float, t1: float | None = None) -> float:
        return float(self.out[channel, self.window(t0, t1)].std())

    def audit(self) -> dict:
        return energy_audit(self.energy[-1], float(self.energy[0, -1]))

    @property
    def bit_axial_velocity(self) -> np.ndarray:
        return self.onode[L.ON_AXIAL_VEL, :, -1]


def simulate(text: str, duration: float, *overrides: str) -> Run:
    return Run(model_of(text, *overrides), duration)


def spectral_peak(t: np.ndarray, x: np.ndarray, f_lo: float, f_hi: float,
                  pad: int = 16) -> float:
    """Frequency (Hz) of the largest spectral peak of x(t) in (f_lo, f_hi).

    Hann window, zero padding by `pad`, then a parabola through the log-magnitudes of
    the three bins around the peak (exact for a Gaussian peak, and a Hann main lobe is
    close to one): the estimate is far finer than the bin width 1/T.
    """
    x = np.asarray(x, float) - np.mean(x)
    nfft = pad * x.size
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size), nfft))
    freq = np.fft.rfftfreq(nfft, t[1] - t[0])
    band = np.nonzero((freq > f_lo) & (freq < f_hi))[0]
    k = band[np.argmax(spectrum[band])]
    a, b, c = np.log(spectrum[k - 1:k + 2])
    # vertex of the parabola through (-1, a), (0, b), (1, c)
    offset = 0.5 * (a - c) / (a - 2.0 * b + c)
    return float((k + offset) * (freq[1] - freq[0]))


def upward_crossings(t: np.ndarray, x: np.ndarray, level: float) -> np.ndarray:
    """Times where x crosses `level` upwards (sample resolution)."""
    above = x > level
    return t[1:][above[1:] & ~above[:-1]]
