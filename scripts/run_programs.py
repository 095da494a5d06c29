#!/usr/bin/env python
"""Run the operation-program examples of configs/programs/ and write their study page.

    python scripts/run_programs.py [all|drill_off|rpm_step|connection|replay] [--out DIR]

- drill_off: configs/programs/drill_off_test.yaml; per WOB step (second half of each
  phase) the bit WOB, ROP, TOB, bit speed, the mechanical specific energy
  MSE = WOB / A + 2 pi N TOB / (A ROP) (Teale 1965; N in rev/s, A the bit area) and the
  founder point (the first step whose ROP gain per kN of bit WOB falls below half that
  of the first step);
- rpm_step: configs/programs/rpm_step_stick_slip.yaml, the two phases;
- connection: configs/programs/connection_to_drilling.yaml, every phase;
- replay: the connection run's surface channels every 0.5 s written as
  configs/programs/connection_surface_log.csv (drillsim.replay.write_surface_log) and
  replayed by configs/programs/replay_connection.yaml; the residuals of hookload and
  surface torque.

Writes the figures docs/studies/programs_*.png and docs/studies/programs.md, whose
numbers all come from these runs. The run files go to --out (default: a temporary
folder).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import h5py  # noqa: E402
import numpy as np  # noqa: E402

from drillsim.config.loader import load_plan  # noqa: E402
from drillsim.plot import plot_run  # noqa: E402
from drillsim.replay import write_surface_log  # noqa: E402
from drillsim.simulation import run  # noqa: E402
from drillsim.summary import summarize  # noqa: E402

PROGRAMS = ROOT / "configs" / "programs"
DOCS = ROOT / "docs" / "studies"
BIT_DIAMETER = 8.75 * 0.0254  # m, the bit of the examples
LOG = PROGRAMS / "connection_surface_log.csv"


def _run(name: str, out: Path) -> tuple[Path, dict]:
    path = out / f"{name}.h5"
    result = run(load_plan(PROGRAMS / f"{name}.yaml"), path, overwrite=True,
                 chunk_wall_target=math.inf)
    print(f"{name}: {result.simulated_time:.0f} s simulated in {result.wall_time:.1f} s")
    return path, summarize(path)


def mse(wob: float, tob: float, rpm: float, rop: float) -> float:
    """Mechanical specific energy, Pa: WOB / A + 2 pi N TOB / (A ROP) (Teale 1965)."""
    area = math.pi * BIT_DIAMETER ** 2 / 4.0
    return wob / area + 2.0 * math.pi * (rpm / 60.0) * tob / (area * rop)


def drill_off(out: Path) -> str:
    path, summary = _run("drill_off_test", out)
    rows = []
    for phase in summary["phases"]:
        m = phase["metrics"]
        rows.append((phase["name"], phase["wob_setpoint"], m["surface_wob_mean"],
                     m["wob_mean"], m["rop_mean"], m["tob_mean"], m["bit_rpm_mean"],
                     mse(m["wob_mean"], m["tob_mean"], m["bit_rpm_mean"], m["rop_mean"]),
                     m["stick_slip_severity"]))
    wob = np.array([r[3] for r in rows])
    rop = np.array([r[4] for r in rows])
    gain = np.diff(rop) / np.diff(wob)  # m/s per N
    below = np.flatnonzero(gain < 0.5 * gain[0])
    founder = (f"{wob[below[0]] / 1e3:.0f} kN of bit WOB (between the steps "
               f"{rows[below[0]][0]} and {rows[below[0] + 1][0]})" if below.size else
               f"not reached up to {wob[-1] / 1e3:.0f} kN of bit WOB: the ROP gain per kN "
               f"stays between {gain.min() * 3600e3:.3f} and {gain.max() * 3600e3:.3f} "
               "m/h per kN")
    _drill_off_figure(rows, DOCS / "programs_drill_off.png")
    table = ["| phase | WOB set point (kN) | surface WOB (kN) | bit WOB (kN) | ROP (m/h) | "
             "TOB (kN m) | bit rpm | MSE (MPa) | severity |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        table.append(f"| {r[0]} | {r[1] / 1e3:.0f} | {r[2] / 1e3:.1f} | {r[3] / 1e3:.1f} | "
                     f"{r[4] * 3600:.2f} | {r[5] / 1e3:.2f} | {r[6]:.1f} | {r[7] / 1e6:.0f} | "
                     f"{r[8]:.2f} |")
    return "\n".join(table) + f"\n\nFounder point: {founder}.\n"


def _drill_off_figure(rows, figure: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wob = [r[3] / 1e3 for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    a.plot(wob, [r[4] * 3600 for r in rows], "o-")
    a.set_xlabel("bit WOB (kN)")
    a.set_ylabel("ROP (m/h)")
    a.grid(alpha=0.3)
    b.plot(wob, [r[7] / 1e6 for r in rows], "s-", color="C1")
    b.set_xlabel("bit WOB (kN)")
    b.set_ylabel("MSE (MPa)")
    b.grid(alpha=0.3)
    fig.suptitle("drill-off test, rotary PDC (detournay), 120 rpm")
    fig.savefig(figure, dpi=110)
    plt.close(fig)


def _phase_table(summary: dict) -> str:
    lines = ["| phase | mode | window (s) | bit WOB (kN) | ROP (m/h) | hookload (kN) | "
             "surface torque (kN m) | bit rpm mean (min-max) | severity |",
             "|---|---|---|---|---|---|---|---|---|"]
    for phase in summary["phases"]:
        m = phase["metrics"]
        sev = "n/a" if m["stick_slip_severity"] is None else f"{m['stick_slip_severity']:.2f}"
        lines.append(f"| {phase['name']} | {phase['mode']} | {m['from']:.1f}-{m['to']:.1f} | "
                     f"{m['wob_mean'] / 1e3:.1f} | {m['rop_mean'] * 3600:.2f} | "
                     f"{m['hookload_mean'] / 1e3:.1f} | {m['surface_torque_mean'] / 1e3:.2f} | "
                     f"{m['bit_rpm_mean']:.1f} ({m['bit_rpm_min']:.1f}-{m['bit_rpm_max']:.1f}) "
                     f"| {sev} |")
    return "\n".join(lines) + "\n"


def rpm_step(out: Path) -> str:
    path, summary = _run("rpm_step_stick_slip", out)
    plot_run(path, DOCS / "programs_rpm_step.png")
    return _phase_table(summary)


def connection(out: Path) -> str:
    path, summary = _run("connection_to_drilling", out)
    plot_run(path, DOCS / "programs_connection.png")
    return _phase_table(summary)


def replay(out: Path) -> str:
    source = out / "connection_to_drilling.h5"
    if not source.exists():
        _run("connection_to_drilling", out)
    rows = write_surface_log(source, LOG, every=0.5)
    path, _ = _run("replay_connection", out)
    metrics = summarize(path, start=0.0)
    with h5py.File(source) as f:
        t = f["time"][:]
        hookload = f["surface/hookload"][:]
        torque = f["surface/torque"][:]
    with h5py.File(path) as f:
        hookload_r = f["surface/hookload"][:]
        torque_r = f["surface/torque"][:]
    _replay_figure(t, hookload, hookload_r, torque, torque_r, DOCS / "programs_replay.png")
    hl, tq = float(np.mean(hookload)), float(np.mean(torque))
    diff = np.abs(hookload_r - hookload)
    first = float(t[np.argmax(diff > 1e3)]) if np.any(diff > 1e3) else float("nan")
    with h5py.File(source) as f:
        turning = float(t[np.argmax(np.abs(f["surface/torque"][:]) > 100.0)])
    return (f"The log has {rows} rows (every 0.5 s). Over the whole run: hookload residual "
            f"RMS {metrics['hookload_residual_rms'] / 1e3:.2f} kN "
            f"({metrics['hookload_residual_rms'] / hl:.2%} of its mean {hl / 1e3:.0f} kN), "
            f"mean {metrics['hookload_residual_mean'] / 1e3:+.2f} kN; surface torque residual "
            f"RMS {metrics['surface_torque_residual_rms'] / 1e3:.3f} kN m "
            f"({metrics['surface_torque_residual_rms'] / tq:.2%} of its mean "
            f"{tq / 1e3:.2f} kN m), mean {metrics['surface_torque_residual_mean'] / 1e3:+.3f} "
            f"kN m. The hookloads agree to 1 kN until {first:.1f} s (the string starts "
            f"turning at {turning:.1f} s); the largest difference is "
            f"{diff.max() / 1e3:.1f} kN at {float(t[np.argmax(diff)]):.1f} s.\n")


def _replay_figure(t, hl, hl_r, tq, tq_r, figure: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 6), sharex=True, constrained_layout=True)
    a.plot(t, hl / 1e3, lw=1.0, label="program (recorded)")
    a.plot(t, hl_r / 1e3, lw=0.8, ls="--", label="replay")
    a.set_ylabel("hookload (kN)")
    a.legend()
    a.grid(alpha=0.3)
    b.plot(t, tq / 1e3, lw=1.0)
    b.plot(t, tq_r / 1e3, lw=0.8, ls="--")
    b.set_ylabel("surface torque (kN m)")
    b.set_xlabel("time (s)")
    b.grid(alpha=0.3)
    fig.savefig(figure, dpi=110)
    plt.close(fig)


PAGE = """# Operation programs: a connection, an rpm step, a drill-off test, and a replay

Produced by `python scripts/run_programs.py` from the plans in `configs/programs/`; every
number below comes from those runs. A program (`operation.program`) is a list of phases
run in order in one simulation; each phase has a mode, a duration and the set points it
changes (unset ones carry over); `ramp_time` is how long the change from the previous
phase takes. How the transitions work (tagging bottom, the quill held while sliding,
pumps off) is in the docstring of `drillsim/program.py`; the outputs are
`/operation/phase` and the set-point channels `/operation/*` of the run file,
`drillsim summary RUN.h5 --phase K|NAME` (the second half of that phase; `--json` adds
every phase under `phases`) and the phase shading of `drillsim plot`. Sweeps set phase
fields by index from 0: `--set operation.program.1.surface_rpm=90`.

## Connection to drilling (`connection_to_drilling.yaml`)

Horizontal well with mud motor and agitator, 0.3 m off bottom after a connection:
pumps on, rotate to 60 rpm, then drill at 60 kN. The autodriller lowers the block at its
feed limit (0.02 m/s) until the bit tags, then holds the surface WOB.

![connection](programs_connection.png)

{connection}
## Rpm step out of stick-slip (`rpm_step_stick_slip.yaml`)

The rotary horizontal well at 60 kN: 60 rpm, then 120 rpm over 5 s.

![rpm step](programs_rpm_step.png)

{rpm_step}
## Drill-off test (`drill_off_test.yaml`)

Rotary PDC bit (Detournay depth-of-cut law, its illustrative defaults), 120 rpm, the
autodriller's surface WOB set point from 20 to 140 kN in 20 kN steps of 60 s; metrics
over the second half of each step.

![drill-off](programs_drill_off.png)

{drill_off}
The depth-of-cut law makes the ROP grow with the bit WOB at a constant rate once the
wear flats carry their contact load, and the model has no mechanism that stops it
(bit balling, poor hole cleaning or whirl, which make a real bit founder); in this
range the string does not stick-slip either. So the test recovers the law's straight
line and its falling MSE; a founder point would come from physics the model does not
have.

## Replay of a synthetic surface log (`replay_connection.yaml`)

The connection run's surface channels (quill speed set point, block height, flow, WOB
set point, mode, and the hookload and torque as "recorded") written every 0.5 s to
`connection_surface_log.csv`, and replayed: the block moves through the logged heights,
the quill set point is linear between rows. The recorded hookload and torque are stored
as `/field/hookload` and `/field/surface_torque`; `drillsim summary` gives the residuals.

![replay](programs_replay.png)

{replay}
The difference appears once the string turns: the replayed quill set point is a
straight line between rows 0.5 s apart instead of the program's smooth ramp, which
shifts the phase of the axial oscillation of the hookload (a few kN) that the turning
string excites. It is largest at the tag (about 46 s), where the autodriller's
continuous feed is replayed as straight lines between rows. tests/programs/test_replay.py
checks the same round trip on a shorter program with a stated tolerance.
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", nargs="?", default="all",
                        choices=["all", "drill_off", "rpm_step", "connection", "replay"])
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        parts = {}
        for name, fn in (("connection", connection), ("rpm_step", rpm_step),
                         ("drill_off", drill_off), ("replay", replay)):
            if args.what in ("all", name):
                parts[name] = fn(out)
        if args.what == "all":
            (DOCS / "programs.md").write_text(PAGE.format(**parts), encoding="utf-8")
            print(f"wrote {DOCS / 'programs.md'}")
        else:
            for text in parts.values():
                print(text)


if __name__ == "__main__":
    main()
