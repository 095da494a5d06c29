#!/usr/bin/env python
"""Benchmark of drillsim on this machine; prints the figures the README quotes.

For the shipped horizontal example at 30 m and 10 m segments (and drilling on the
unlumped mesh of the earlier versions, `simulation.lump_short_components: false`, and
with `simulation.integrator.safety: 0.8` on either mesh, docs/verification/safety.md): nodes, dt, real-time factor (simulated
seconds per wall second of the run loop, its writing included) and the same per CPU
second (the writer thread's time included), fixed steps per second and node updates per
second, peak memory of the run; compile time cold (empty numba cache) and cached;
wall time of whole CLI commands from a fresh process (validate, torque-drag, a 1 s run;
the median of five, with the package's bytecode compiled as a first import writes it);
torque-drag on 10,000 segments.

Responsiveness (the wall-time limits the tests no longer assert, issue 19): rerun of a
finished sweep (every case reused), the error for an unreachable Dask scheduler, the
delay from SIGINT to the exit of a running `drillsim run`, and the peak memory of a run
10x longer (the samples go to disk in chunks, so it should not grow).

Friction laws (issue 11): the 30 m example drilling with the open hole on the
`stribeck` and the `threshold` law, against the same run with the element.

Implicit scheme (issue 16.3): the example at about 1000 and 3000 nodes (segment length
2.87 and 0.957 m), drilling, with `simulation.integrator.method: implicit` (targets: 20x
and 2x real time on one core; scripts/implicit_accuracy.py compares it with the fixed
step).

Side by side (issue 16): `--against REV` exports the git revision REV to a temporary
folder and runs the speed cases on it and on this tree, interleaved in one invocation
(best of `--repeats`), with the same plan files (this tree's), each tree with its own
numba cache, and prints the ratio this/REV: of the whole run loop (wall and CPU) and of
the step kernel alone (the time the loop spends in run_chunk, apart from writing); the
cases are the speed cases and the 1000-node implicit one (2.87 m, drilling);
then a cached `drillsim run` of 1 s from a fresh process, each tree's in turn (median
and minimum wall time, median CPU time, of 5 x repeats runs each).

Usage:  python scripts/bench.py [--duration 20] [--json]
            [--section all|speed|responsiveness|laws|implicit]
        python scripts/bench.py --against REV [--repeats 3] [--duration 20]
            [--set KEY=VALUE (this tree)] [--set-both KEY=VALUE]
Each timed simulation runs in its own process (single core: NUMBA_NUM_THREADS=1).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "configs" / "horizontal_well.yaml"
CLI_REPEATS = 5  # runs of each whole CLI command (their median is quoted)

RUN_ONE = r"""
import json, resource, sys, time
t0 = time.perf_counter()
from pathlib import Path
from drillsim.config.loader import load_plan
from drillsim import simulation
from drillsim.stability import model_step_limit
plan, seg, duration, out, mode = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5]
overrides = ([f"simulation.segment_length={seg}", f"operation.mode={mode}",
              f"simulation.duration={duration}"] + sys.argv[6:])
loaded = load_plan(plan, overrides)
t_load = time.perf_counter()
# compile (or load from cache) with a tiny run first
short = load_plan(plan, overrides + ["simulation.duration=0.02"])
simulation.run(short, Path(out), overwrite=True)
t_compiled = time.perf_counter()
# the time the run loop spends in the step kernel (run_chunk of the fixed or the
# implicit solver), apart from writing
from drillsim.solvers import fixed as _fixed
_in_kernel = [0.0]
def _timing(plain):
    def timed(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return plain(self, *args, **kwargs)
        finally:
            _in_kernel[0] += time.perf_counter() - t
    return timed
_solvers = [_fixed.FixedStepSolver]
try:  # a revision from before method implicit has no such solver
    from drillsim.solvers import implicit as _implicit
    _solvers.append(_implicit.ImplicitSolver)
except ImportError:
    pass
for _cls in _solvers:
    _cls.run_chunk = _timing(_cls.__dict__["run_chunk"])
cpu0 = time.process_time()
result = simulation.run(loaded, Path(out), overwrite=True)
cpu = time.process_time() - cpu0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
model = simulation.prepare(loaded)
import drillsim as _package
print(json.dumps({
    "package": str(Path(_package.__file__).resolve().parent.parent),
    "nodes": result.n_nodes, "dt": result.dt,
    "stable_dt": model_step_limit(model).stable_time_step,
    "simulated": result.simulated_time, "wall": result.wall_time,
    "realtime_factor": result.realtime_factor,
    "steps_per_s": result.simulated_time / result.dt / result.wall_time,
    "node_updates_per_s": result.simulated_time / result.dt / result.wall_time * result.n_nodes,
    "ns_per_node_step": 1e9 * result.wall_time * result.dt / (result.simulated_time * result.n_nodes),
    # the step kernel alone (fixed or implicit; 0 for LSODA, not timed)
    "kernel_ns_per_node_step": 1e9 * _in_kernel[0] * result.dt / (result.simulated_time * result.n_nodes),
    "first_call_s": t_compiled - t_load, "import_and_load_s": t_load - t0,
    "peak_memory_mb": peak,
    "cpu_s": cpu, "realtime_factor_cpu": result.simulated_time / cpu,
    "energy_relative_residual": result.energy["relative_residual"],
}))
"""

TD_10K = r"""
import time, numpy as np
from drillsim.segments import SegmentBundle
from drillsim.torque_drag import torque_drag
n = 10000
L = np.full(n, 0.287)
s = np.cumsum(L); top = s - L
inc = np.clip((s - 1100.0) / 171.887, 0.0, np.pi / 2)
inc_top = np.clip((top - 1100.0) / 171.887, 0.0, np.pi / 2)
z = np.zeros(n)
b = SegmentBundle(md_top=top, md_bottom=s, length=L, inc_top=inc_top, inc_bottom=inc,
    inc_mean=0.5 * (inc + inc_top), azi_top=z, azi_bottom=z, azi_mean=z, dinc=inc - inc_top,
    dazi=z, dogleg=inc - inc_top, tvd_bottom=s, od=z + 0.1143, id=z + 0.09718,
    area=z + 2.844e-3, polar_moment=z + 8e-6, contact_radius=z + 0.079, hole_diameter=z + 0.2223,
    cased=z, mu_static=z + 0.3, mu_kinetic=z + 0.25, mass=L * 27.4, mass_steel=L * 27.4,
    inertia=L * 0.077, k_axial=5.9e8 / L, k_torsion=6.3e5 / L, weight_air=L * 268.8,
    weight_buoyed=L * 229.4, component_index=np.zeros(n, dtype=np.int64))
torque_drag(b)
t0 = time.perf_counter()
for _ in range(10):
    torque_drag(b)
print((time.perf_counter() - t0) / 10)
"""


def run_py(code: str, *args: str, env: dict | None = None, cwd: Path | None = None) -> str:
    """Run `code` in a fresh interpreter; its last line of output. `python -c` puts the
    working folder first on sys.path, so a run meant for another tree (PYTHONPATH) must
    also run in that tree (`cwd`), or it imports this tree's package."""
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          env=env, cwd=cwd, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"benchmark step failed:\n{proc.stderr}")
    return proc.stdout.strip().splitlines()[-1]


def timed(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr}")
    return wall


RSS_RUN = r"""
import resource, sys
from pathlib import Path
from drillsim import simulation
from drillsim.config.loader import load_plan
simulation.run(load_plan(sys.argv[1]), Path(sys.argv[2]), overwrite=True,
               duration=float(sys.argv[3]))
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)  # MiB on Linux
"""

SWEEP_CLI = "from drillsim.cli import app; app()"


def responsiveness(env: dict, tmp: Path) -> dict:
    """Wall times and memory that users feel; the tests check the behaviour behind them
    (counts of reused cases, exit codes, chunked writes), not these numbers."""
    import signal
    import socket

    out: dict = {}
    exe = str(Path(sys.executable).parent / "drillsim")
    # a finished 2-case sweep, then the rerun that reuses both
    study = tmp / "study.yaml"
    study.write_text(f"base: {PLAN}\noutput: {tmp / 'sweep'}\n"
                     "grid:\n  simulation.duration: [1]\n  operation.surface_rpm: [50, 70]\n")
    sweep = [sys.executable, "-c", SWEEP_CLI, "sweep", str(study), "--json"]
    timed(sweep, env)
    out["sweep_rerun_all_reused_s"] = timed(sweep, env)
    # an unreachable scheduler: the time to the exit-2 message
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    t0 = time.perf_counter()
    subprocess.run(sweep + ["--scheduler", f"tcp://127.0.0.1:{port}"], capture_output=True,
                   env=env, check=False)
    out["unreachable_scheduler_s"] = time.perf_counter() - t0
    # SIGINT latency of a running simulation: from the signal to the exit
    h5 = tmp / "long.h5"
    proc = subprocess.Popen([exe, "run", str(PLAN), "-o", str(h5), "--duration", "3600", "-q",
                             "--set", "simulation.output.interval=0.05"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not h5.exists() and proc.poll() is None:
        time.sleep(0.01)
    time.sleep(1.0)
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=120)
    out["sigint_to_exit_s"] = time.perf_counter() - t0
    # peak memory of a 10 s and a 100 s run
    for duration in (10, 100):
        out[f"peak_memory_{duration}s_run_mb"] = float(
            run_py(RSS_RUN, str(PLAN), str(tmp / f"rss{duration}.h5"), str(duration), env=env))
    return out


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--section",
                        choices=("all", "speed", "responsiveness", "laws", "implicit"),
                        default="all",
                        help="which figures to measure")
    parser.add_argument("--against", metavar="REV",
                        help="also run the speed cases on git revision REV, side by side")
    parser.add_argument("--repeats", type=int, default=3,
                        help="with --against: interleaved repeats, the best of each counts")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="with --against: a plan override for this tree's runs only "
                        "(a key REV may not know), e.g. simulation.lump_short_components=true")
    parser.add_argument("--set-both", action="append", default=[], metavar="KEY=VALUE",
                        help="with --against: a plan override for the runs of both trees")
    args = parser.parse_args()
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    if args.against:
        side_by_side(args.against, env, args.duration, args.repeats, args.json, args.set,
                     args.set_both)
        return
    results: dict = {"machine": machine(), "duration": args.duration}
    if args.section in ("all", "responsiveness"):
        with tempfile.TemporaryDirectory() as tmp:
            results["responsiveness"] = responsiveness(env, Path(tmp))
    if args.section == "responsiveness":
        _print_responsiveness(results, args.json)
        return
    if args.section in ("all", "laws"):
        with tempfile.TemporaryDirectory() as tmp:
            results["laws"] = friction_laws(env, str(Path(tmp) / "laws.h5"), args.duration)
    if args.section == "laws":
        _print_laws(results, args.json)
        return
    if args.section in ("all", "implicit"):
        with tempfile.TemporaryDirectory() as tmp:
            results["implicit"] = implicit_cases(env, str(Path(tmp) / "implicit.h5"),
                                                 args.duration)
    if args.section == "implicit":
        _print_implicit(results, args.json)
        return
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "bench.h5")
        cold_env = dict(env, NUMBA_CACHE_DIR=str(Path(tmp) / "numba-cold"))
        cold = json.loads(run_py(RUN_ONE, str(PLAN), "30", "0.1", out, "rotating_off_bottom",
                                 env=cold_env))
        cached = json.loads(run_py(RUN_ONE, str(PLAN), "30", "0.1", out, "rotating_off_bottom",
                                   env=cold_env))
        results["compile_cold_s"] = cold["first_call_s"]
        results["compile_cached_s"] = cached["first_call_s"]
        for seg in ("30", "10"):
            for mode in ("rotating_off_bottom", "drilling"):
                r = json.loads(run_py(RUN_ONE, str(PLAN), seg, str(args.duration), out, mode,
                                      env=env))
                results[f"seg{seg}_{mode}"] = r
            # the same string with each short component on a segment of its own
            r = json.loads(run_py(RUN_ONE, str(PLAN), seg, str(args.duration), out, "drilling",
                                  UNLUMPED, env=env))
            results[f"seg{seg}_drilling_unlumped"] = r
            # the default step at 0.8 of the limit (docs/verification/safety.md), on the
            # default mesh and unlumped
            for key, extra in (("drilling_safety", (SAFETY_08,)),
                               ("drilling_unlumped_safety", (UNLUMPED, SAFETY_08))):
                r = json.loads(run_py(RUN_ONE, str(PLAN), seg, str(args.duration), out,
                                      "drilling", *extra, env=env))
                results[f"seg{seg}_{key}"] = r
        exe = str(Path(sys.executable).parent / "drillsim")
        # the package's bytecode, as a user's Python writes it at the first import (an
        # environment with PYTHONDONTWRITEBYTECODE, such as CI here, would otherwise
        # compile drillsim's own modules at every start, 0.1-0.15 s of it)
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "drillsim")],
                       check=False, capture_output=True)
        for key, cmd in (("cli_validate_s", [exe, "validate", str(PLAN)]),
                         ("cli_torque_drag_s", [exe, "torque-drag", str(PLAN)]),
                         ("cli_run_1s_s", [exe, "run", str(PLAN), "-o", out, "--overwrite",
                                           "--duration", "1", "--quiet"])):
            walls = sorted(timed(cmd, env) for _ in range(CLI_REPEATS))
            results[key] = walls[len(walls) // 2]  # the median
            results[key.replace("_s", "_range_s")] = [walls[0], walls[-1]]
        results["torque_drag_10k_segments_s"] = float(run_py(TD_10K, env=env))
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"machine: {results['machine']}")
    print(f"numba compile of the run kernels: cold {results['compile_cold_s']:.1f} s, "
          f"cached {results['compile_cached_s']:.2f} s")
    print(f"{'case':<46}{'nodes':>6}{'dt ms':>8}{'RT x':>7}{'CPU x':>7}{'steps/s':>9}"
          f"{'ns/node-step':>13}{'mem MB':>7}{'E res':>9}")
    for seg in ("30", "10"):
        for mode in ("rotating_off_bottom", "drilling", "drilling_unlumped", "drilling_safety",
                     "drilling_unlumped_safety"):
            r = results[f"seg{seg}_{mode}"]
            label = seg + " m segments, " + mode.replace("_unlumped", ", unlumped").replace(
                "_safety", ", safety 0.8")
            print(f"{label:<46}{r['nodes']:>6}{r['dt'] * 1e3:>8.3f}"
                  f"{r['realtime_factor']:>7.0f}{r['realtime_factor_cpu']:>7.0f}"
                  f"{r['steps_per_s']:>9.0f}"
                  f"{r['ns_per_node_step']:>13.1f}{r['peak_memory_mb']:>7.0f}"
                  f"{r['energy_relative_residual']:>9.1e}")
    spans = {key: "{:.2f}-{:.2f}".format(*results[key.replace("_s", "_range_s")])
             for key in ("cli_validate_s", "cli_torque_drag_s", "cli_run_1s_s")}
    print(f"CLI from a fresh process, median of {CLI_REPEATS} (range): validate "
          f"{results['cli_validate_s']:.2f} s ({spans['cli_validate_s']}), torque-drag "
          f"{results['cli_torque_drag_s']:.2f} s ({spans['cli_torque_drag_s']}), run of 1 s "
          f"{results['cli_run_1s_s']:.2f} s ({spans['cli_run_1s_s']})")
    print(f"torque-drag on 10,000 segments: {results['torque_drag_10k_segments_s'] * 1e3:.1f} ms")
    if "responsiveness" in results:
        _print_responsiveness(results, False, header=False)
    if "laws" in results:
        _print_laws(results, False, header=False)
    if "implicit" in results:
        _print_implicit(results, False, header=False)


UNLUMPED = "simulation.lump_short_components=false"
SAFETY_08 = "simulation.integrator.safety=0.8"
SPEED_CASES = [("30", "rotating_off_bottom"), ("30", "drilling"),
               ("10", "rotating_off_bottom"), ("10", "drilling")]
# the side-by-side cases (--against): the speed cases, and the 1000-node implicit case
IMPLICIT = "simulation.integrator.method=implicit"
SIDE_CASES = [(seg, mode, ()) for seg, mode in SPEED_CASES] + [("2.87", "drilling",
                                                                 (IMPLICIT,))]


def export_revision(rev: str, into: Path) -> Path:
    """`git archive REV` of this repository unpacked into `into`/REV: a clean tree of
    that revision, nothing of the working copy."""
    tree = into / "rev"
    tree.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", rev],
                             capture_output=True, check=False)
    if archive.returncode != 0:
        raise SystemExit(f"git archive {rev} failed: {archive.stderr.decode().strip()}")
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
    return tree


def side_by_side(rev: str, env: dict, duration: float, repeats: int, as_json: bool,
                 this_overrides: list[str] | None = None,
                 both_overrides: list[str] | None = None) -> None:
    """The speed cases on this tree and on REV, interleaved, best of `repeats` each;
    `this_overrides` (KEY=VALUE) apply to this tree's runs only, `both_overrides` to
    both."""
    label = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", rev],
                           capture_output=True, text=True, check=False).stdout.strip() or rev
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        other = export_revision(rev, tmp_path)
        trees = {"this": ROOT, label: other}
        envs = {}
        for name, tree in trees.items():
            # each tree imports its own package and keeps its own kernel cache
            envs[name] = dict(env, PYTHONPATH=str(tree),
                              NUMBA_CACHE_DIR=str(tmp_path / f"numba-{name}"))
        out = str(tmp_path / "bench.h5")
        best: dict = {}
        extra = {name: list(both_overrides or []) + (list(this_overrides or [])
                                                      if name == "this" else [])
                 for name in trees}
        for name in trees:  # compile once per tree (fixed and implicit), outside the timing
            first = json.loads(run_py(RUN_ONE, str(PLAN), "30", "0.05", out, "drilling",
                                      *extra[name], env=envs[name], cwd=trees[name]))
            if Path(first["package"]) != Path(trees[name]).resolve():
                raise SystemExit(f"the {name} runs imported drillsim from {first['package']}, "
                                 f"not from {trees[name]}")
            run_py(RUN_ONE, str(PLAN), "30", "0.05", out, "drilling", IMPLICIT, *extra[name],
                   env=envs[name], cwd=trees[name])
        for _ in range(repeats):
            for seg, mode, case_overrides in SIDE_CASES:
                for name in trees:
                    r = json.loads(run_py(RUN_ONE, str(PLAN), seg, str(duration), out, mode,
                                          *case_overrides, *extra[name], env=envs[name],
                                          cwd=trees[name]))
                    key = (seg, mode, name)
                    if key not in best or r["steps_per_s"] > best[key]["steps_per_s"]:
                        best[key] = dict(r, realtime_factor_cpu=max(
                            r["realtime_factor_cpu"],
                            best.get(key, r)["realtime_factor_cpu"]))
                    else:  # the best CPU figure is kept on its own
                        best[key]["realtime_factor_cpu"] = max(
                            best[key]["realtime_factor_cpu"], r["realtime_factor_cpu"])
                    # and the fastest kernel of the repeats (ns per node-step)
                    best[key]["kernel_ns_per_node_step"] = min(
                        best[key].get("kernel_ns_per_node_step", math.inf),
                        r["kernel_ns_per_node_step"])
        startup = cli_run_side_by_side(trees, envs, out, repeats)
    rows = []
    for seg, mode, case_overrides in SIDE_CASES:
        this, that = best[(seg, mode, "this")], best[(seg, mode, label)]
        implicit = ", implicit" if IMPLICIT in case_overrides else ""
        rows.append({"case": f"{seg} m segments, {mode}{implicit}", "nodes": this["nodes"],
                     "this_realtime_factor": this["realtime_factor"],
                     f"{label}_realtime_factor": that["realtime_factor"],
                     "this_dt": this["dt"], f"{label}_dt": that["dt"],
                     "this_ns_per_node_step": this["ns_per_node_step"],
                     f"{label}_ns_per_node_step": that["ns_per_node_step"],
                     "this_kernel_ns_per_node_step": this["kernel_ns_per_node_step"],
                     f"{label}_kernel_ns_per_node_step": that["kernel_ns_per_node_step"],
                     "speedup_kernel": (that["kernel_ns_per_node_step"]
                                        / this["kernel_ns_per_node_step"]),
                     "speedup": this["realtime_factor"] / that["realtime_factor"],
                     # CPU seconds of the whole simulation.run (model build and file
                     # included): steadier than wall time on a loaded machine
                     "speedup_cpu": this["realtime_factor_cpu"] / that["realtime_factor_cpu"]})
    if as_json:
        print(json.dumps({"machine": machine(), "against": label, "duration": duration,
                          "repeats": repeats, "cases": rows, "cli_run_1s": startup},
                         indent=2))
        return
    print(f"machine: {machine()}; this tree against {label}, {duration:g} s simulated, "
          f"best of {repeats}" + (f"; this tree with {' '.join(this_overrides)}"
                                  if this_overrides else "")
          + (f"; both with {' '.join(both_overrides)}" if both_overrides else ""))
    print(f"{'case':<36}{'nodes':>6}{'RT x this':>11}{'RT x ' + label:>14}{'ratio':>8}"
          f"{'dt ms this':>12}{'dt ' + label:>12}{'ns/node-step this':>19}{label:>9}"
          f"{'CPU ratio':>11}{'kernel ns this':>16}{label:>9}{'kernel ratio':>14}")
    for row in rows:
        print(f"{row['case']:<36}{row['nodes']:>6}{row['this_realtime_factor']:>11.0f}"
              f"{row[f'{label}_realtime_factor']:>14.0f}{row['speedup']:>8.2f}"
              f"{1e3 * row['this_dt']:>12.3f}{1e3 * row[f'{label}_dt']:>12.3f}"
              f"{row['this_ns_per_node_step']:>19.1f}{row[f'{label}_ns_per_node_step']:>9.1f}"
              f"{row['speedup_cpu']:>11.2f}{row['this_kernel_ns_per_node_step']:>16.1f}"
              f"{row[f'{label}_kernel_ns_per_node_step']:>9.1f}{row['speedup_kernel']:>14.2f}")
    this, that = startup["this"], startup[label]
    print(f"`drillsim run` of 1 s simulated from a fresh process, interleaved, "
          f"{len(this['walls'])} each: median {this['median']:.2f} s this (min "
          f"{this['min']:.2f}), {that['median']:.2f} s {label} (min {that['min']:.2f}); "
          f"ratio of medians {that['median'] / this['median']:.2f}, of CPU medians "
          f"{that['cpu_median'] / this['cpu_median']:.2f}")


def cli_run_side_by_side(trees: dict, envs: dict, out: str, repeats: int) -> dict:
    """A cached `drillsim run` of 1 s simulated from a fresh process, each tree's CLI in
    turn (its bytecode compiled first, as a user's first import writes it), CLI_REPEATS
    x repeats runs each: median and minimum of the wall time, median of the CPU time."""
    import resource
    import statistics

    for tree in trees.values():
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(Path(tree) / "drillsim")],
                       check=False, capture_output=True)
    code = "from drillsim.cli import app; app()"
    cmd = ["run", str(PLAN), "-o", out, "--overwrite", "--duration", "1", "--quiet"]
    walls: dict = {name: [] for name in trees}
    cpus: dict = {name: [] for name in trees}
    for name in trees:  # a first run each, untimed (kernels loaded, unit strings read)
        subprocess.run([sys.executable, "-c", code, *cmd], env=envs[name], cwd=trees[name],
                       capture_output=True, check=True)
    for _ in range(CLI_REPEATS * repeats):
        for name in trees:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code, *cmd], env=envs[name],
                           cwd=trees[name], capture_output=True, check=True)
            walls[name].append(time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus[name].append(after.ru_utime + after.ru_stime
                              - before.ru_utime - before.ru_stime)
    return {name: {"walls": walls[name], "median": statistics.median(walls[name]),
                   "min": min(walls[name]), "cpu_median": statistics.median(cpus[name])}
            for name in trees}


# (segment length, mode, target real-time factor): about 1000 and 3000 nodes
IMPLICIT_CASES = [("2.87", "drilling", 20.0), ("0.957", "drilling", 2.0)]


def implicit_cases(env: dict, out: str, duration: float, repeats: int = 3) -> dict:
    """The fine-mesh cases with method implicit, best of `repeats` (one core)."""
    best: dict = {}
    for _ in range(repeats):
        for seg, mode, target in IMPLICIT_CASES:
            r = json.loads(run_py(RUN_ONE, str(PLAN), seg, str(duration), out, mode,
                                  IMPLICIT, env=env))
            key = f"seg{seg}_{mode}_implicit"
            if key not in best or r["realtime_factor"] > best[key]["realtime_factor"]:
                best[key] = dict(r, target_realtime_factor=target)
    return best


def _print_implicit(results: dict, as_json: bool, header: bool = True) -> None:
    if as_json:
        print(json.dumps(results, indent=2))
        return
    if header:
        print(f"machine: {results['machine']}")
    for key, r in results["implicit"].items():
        print(f"{key:<34}{r['nodes']:>6}{r['dt'] * 1e3:>8.3f}{r['realtime_factor']:>8.1f}"
              f" (target {r['target_realtime_factor']:g})  E res "
              f"{r['energy_relative_residual']:.1e}")


LAW_OVERRIDES = {
    "element": [],
    "stribeck": ["wellbore.1.friction={static: 0.30, kinetic: 0.25, law: stribeck, "
                 "stribeck_speed: 0.01}"],
    "threshold": ["wellbore.1.friction={static: 0.30, kinetic: 0.25, law: threshold, "
                  "threshold_speed: 0.01}"],
}


def friction_laws(env: dict, out: str, duration: float, repeats: int = 3) -> dict:
    """Steps per second of the 30 m example drilling with each open-hole friction law,
    interleaved `repeats` times (the best of each), and the cost against the element."""
    best: dict = {}
    for _ in range(repeats):
        for law, overrides in LAW_OVERRIDES.items():
            r = json.loads(run_py(RUN_ONE, str(PLAN), "30", str(duration), out, "drilling",
                                  *overrides, env=env))
            best[law] = max(best.get(law, 0.0), r["steps_per_s"])
    return {law: {"steps_per_s": v, "cost_vs_element": best["element"] / v - 1.0}
            for law, v in best.items()}


def _print_laws(results: dict, as_json: bool, header: bool = True) -> None:
    if as_json:
        print(json.dumps(results, indent=2))
        return
    if header:
        print(f"machine: {results['machine']}")
    for law, r in results["laws"].items():
        print(f"friction law {law:<10} {r['steps_per_s']:>9.0f} steps/s  "
              f"cost vs element {100 * r['cost_vs_element']:+.1f} %")


def _print_responsiveness(results: dict, as_json: bool, header: bool = True) -> None:
    if as_json:
        print(json.dumps(results, indent=2))
        return
    r = results["responsiveness"]
    if header:
        print(f"machine: {results['machine']}")
    print(f"sweep rerun, every case reused: {r['sweep_rerun_all_reused_s']:.2f} s; "
          f"unreachable scheduler reported in {r['unreachable_scheduler_s']:.2f} s; "
          f"SIGINT to exit {r['sigint_to_exit_s']:.2f} s")
    print(f"peak memory of a run: 10 s {r['peak_memory_10s_run_mb']:.0f} MB, "
          f"100 s {r['peak_memory_100s_run_mb']:.0f} MB")


if __name__ == "__main__":
    main()
