#!/usr/bin/env python
"""Write the example agitator bench data of fielddata/ from stated laws and noise.

Two files (described in fielddata/agitator_README.md):

* ``fielddata/agitator_bench_test.csv``: a flow-loop test of an agitator at 12 flow rates,
  200-600 gpm evenly spaced (written to 0.01 gpm). At each flow rate Q (m3/s):

      valve frequency       f   = C_F_TRUE * Q        C_F_TRUE = 508 Hz/(m3/s)
      force amplitude       F_a = C_FORCE_TRUE * Q^2  C_FORCE_TRUE = 4.0e7 N/(m3/s)^2
      tool pressure drop    dp  = C_P_TRUE * Q^2      C_P_TRUE = 3.5e9 Pa/(m3/s)^2

  (the MODEL.md 7.1 defaults for f and F_a), each multiplied by (1 + 0.03 z) with z an
  independent standard normal: 3 % Gaussian relative noise, seed SEED. The flow rate is
  the set point and carries no noise. Columns: flow_rate_gpm, frequency_Hz,
  force_amplitude_kN, pressure_drop_psi.

* ``fielddata/agitator_force_table.csv``: a measured-style force-time record for replay
  (``force_table:`` on the agitator component): three periods of a valve pulse at
  TABLE_FREQUENCY = 16 Hz. The valve flow area varies as
  A(phase) = A_min + (A_max - A_min) (1 + cos 2 pi phase) / 2 with A_min / A_max = 0.35,
  the pressure pulse as 1 / A^2; the force is that shape minus its mean, scaled to a half
  peak-to-peak of TABLE_AMPLITUDE = 40 kN, plus 1 % (of 40 kN) Gaussian noise. 128
  samples per period; the last row (t = 3 / 16 s) repeats the first so the record closes
  on itself and the repeat period is t_last - t_first. Columns: time_s, force_kN.

Usage:  python scripts/make_agitator_bench.py [--out-dir fielddata]
Deterministic: running it again rewrites the same files.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

GPM = 3.785411784e-3 / 60.0  # m3/s per US gallon per minute
PSI = 6894.757293168361  # Pa per psi

C_F_TRUE = 508.0  # Hz/(m3/s)
C_FORCE_TRUE = 4.0e7  # N/(m3/s)^2
C_P_TRUE = 3.5e9  # Pa/(m3/s)^2
NOISE = 0.03  # relative standard deviation
N_FLOWS = 12
Q_MIN_GPM, Q_MAX_GPM = 200.0, 600.0
SEED = 20170807

TABLE_FREQUENCY = 16.0  # Hz
TABLE_AMPLITUDE = 40.0  # kN, half peak-to-peak of the noise-free pulse
TABLE_PERIODS = 3
TABLE_SAMPLES_PER_PERIOD = 128
TABLE_AREA_RATIO = 0.35  # A_min / A_max of the valve
TABLE_NOISE = 0.01  # of TABLE_AMPLITUDE
TABLE_SEED = 20170808

BENCH_NAME = "agitator_bench_test.csv"
TABLE_NAME = "agitator_force_table.csv"


def make_bench(n: int = N_FLOWS, noise: float = NOISE, seed: int = SEED,
               q_min_gpm: float = Q_MIN_GPM, q_max_gpm: float = Q_MAX_GPM,
               c_f: float = C_F_TRUE, c_force: float = C_FORCE_TRUE,
               c_p: float = C_P_TRUE) -> list[dict[str, float]]:
    """Rows of a synthetic bench test, in the file's units (gpm, Hz, kN, psi), rounded
    as written."""
    rng = np.random.default_rng(seed)
    q_gpm = np.round(np.linspace(q_min_gpm, q_max_gpm, n), 2)
    q = q_gpm * GPM
    z = rng.standard_normal((3, n))
    f = c_f * q * (1.0 + noise * z[0])
    force = c_force * q**2 * (1.0 + noise * z[1])
    dp = c_p * q**2 * (1.0 + noise * z[2])
    return [
        {"flow_rate_gpm": float(a), "frequency_Hz": round(float(b), 4),
         "force_amplitude_kN": round(float(c) / 1e3, 4), "pressure_drop_psi": round(float(d) / PSI, 2)}
        for a, b, c, d in zip(q_gpm, f, force, dp)
    ]


def pulse_shape(phase: np.ndarray, area_ratio: float = TABLE_AREA_RATIO) -> np.ndarray:
    """Zero-mean valve pulse of half peak-to-peak 1 at `phase` (cycles)."""
    fine = np.linspace(0.0, 1.0, 4096, endpoint=False)

    def raw(p):
        area = area_ratio + (1.0 - area_ratio) * 0.5 * (1.0 + np.cos(2.0 * np.pi * p))
        return 1.0 / area**2

    ref = raw(fine)
    mean, half_range = ref.mean(), 0.5 * (ref.max() - ref.min())
    return (raw(np.asarray(phase)) - mean) / half_range


def make_force_table(frequency: float = TABLE_FREQUENCY, amplitude_kN: float = TABLE_AMPLITUDE,
                     periods: int = TABLE_PERIODS, samples: int = TABLE_SAMPLES_PER_PERIOD,
                     noise: float = TABLE_NOISE, seed: int = TABLE_SEED
                     ) -> list[tuple[float, float]]:
    """(time_s, force_kN) rows spanning exactly `periods` periods, last row = first."""
    rng = np.random.default_rng(seed)
    k = np.arange(periods * samples)
    t = k / (samples * frequency)
    force = amplitude_kN * pulse_shape(k / samples) + noise * amplitude_kN * rng.standard_normal(k.size)
    rows = [(round(float(a), 9), round(float(b), 4)) for a, b in zip(t, force)]
    rows.append((round(periods / frequency, 9), rows[0][1]))
    return rows


def write_bench(path: Path, rows: list[dict[str, float]]) -> None:
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)


def write_force_table(path: Path, rows: list[tuple[float, float]]) -> None:
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(["time_s", "force_kN"])
        writer.writerows(rows)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=ROOT / "fielddata")
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    write_bench(args.out_dir / BENCH_NAME, make_bench())
    write_force_table(args.out_dir / TABLE_NAME, make_force_table())
    print(f"wrote {args.out_dir / BENCH_NAME} and {args.out_dir / TABLE_NAME}")


if __name__ == "__main__":
    main()
