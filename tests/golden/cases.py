"""The golden-output cases: short runs of every shipped plan and of the options that
select a different code path (modes, top-drive controls, bit models, coupling, friction
laws, the implicit scheme, LSODA).

`scripts/make_golden.py` writes `tests/golden/<name>.h5` from them; `test_golden.py`
re-runs each and requires every dataset to be identical to the last bit. A refactor
must leave them unchanged; a physics change regenerates them in its own commit, with a
CHANGELOG line that says what moved and by how much.

The kernels compile with fast-math (reassociation, fused multiply-add), so the host
CPU's vector width and FMA unit change the last bits of a result. Golden runs are
therefore made and checked in a subprocess that compiles for the baseline x86-64 CPU
(`PORTABLE_ENV`): the same bits on every x86-64 machine, whatever it was made on.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
GOLDEN = Path(__file__).resolve().parent

# short runs: a 0.5 s start-up ramp, 3 s simulated, a sample every 0.1 s
SHORT = ["operation.ramp_time=0.5", "simulation.output.interval=0.1"]
# every case below runs on the discretisation of the earlier versions (each component its
# own segments), which stays the regression reference; the `*_lumped` cases
# (LUMPED_CASES) run on the default mesh, short components lumped (drillsim.lumping)
UNLUMPED = ["simulation.lump_short_components=false"]
DURATION = 3.0
LSODA_DURATION = 0.4

HW = "horizontal_well.yaml"
CASES: dict[str, tuple[str, list[str], float]] = {
    "hw_rotating": (HW, [], DURATION),
    "hw_drilling": (HW, ["operation.mode=drilling"], DURATION),
    "hw_sliding": (HW, ["operation.mode=sliding"], DURATION),
    "hw_pick_up": (HW, ["operation.mode=pick_up"], DURATION),
    "hw_slack_off": (HW, ["operation.mode=slack_off"], DURATION),
    "hw_pi": (HW, ["top_drive.control=pi"], DURATION),
    "hw_soft_torque": (HW, ["top_drive.control=soft_torque", "operation.mode=drilling"],
                       DURATION),
    "hw_prescribed": (HW, ["top_drive.model=prescribed"], DURATION),
    "hw_independent": (HW, ["simulation.friction_coupling=independent",
                            "operation.mode=drilling"], DURATION),
    "hw_tension_above": (HW, ["simulation.normal_force_tension=above"], DURATION),
    "hw_detournay": (HW, ["bit_rock.model=detournay", "operation.mode=drilling"], DURATION),
    "hw_spring": (HW, ["bit_rock.model=spring", "operation.mode=drilling"], DURATION),
    # the low-speed laws on the open hole (friction_laws; the law dispatch of each step)
    "hw_stribeck": (HW, ["operation.mode=drilling", "wellbore.1.friction.law=stribeck",
                         "wellbore.1.friction.stribeck_speed=0.05"], DURATION),
    "hw_threshold": (HW, ["operation.mode=sliding", "wellbore.1.friction.law=threshold"],
                     DURATION),
    # the implicit scheme (kernels/implicit_step.py)
    "hw_implicit": (HW, ["simulation.integrator.method=implicit", "operation.mode=drilling"],
                    DURATION),
    "rotary_implicit_independent": ("horizontal_well_rotary.yaml", [
        "simulation.integrator.method=implicit", "simulation.friction_coupling=independent",
        "wellbore.1.friction.law=threshold"], DURATION),
    "rotary_rotating": ("horizontal_well_rotary.yaml", [], DURATION),
    "rotary_drilling": ("horizontal_well_rotary.yaml", ["operation.mode=drilling"], DURATION),
    "vertical": ("vertical_well.yaml", [], DURATION),
    "build_and_hold": ("build_and_hold_well.yaml", [], DURATION),
    "twin": ("twin_well.yaml", [], DURATION),
    "volve_f9a": ("volve_f9a.yaml", [], DURATION),
    "lsoda_rotary": ("horizontal_well_rotary.yaml", ["simulation.integrator.method=lsoda"],
                     LSODA_DURATION),
    "lsoda_drilling": (HW, ["simulation.integrator.method=lsoda", "operation.mode=drilling",
                            "top_drive.control=soft_torque"], LSODA_DURATION),
    "lsoda_detournay": ("horizontal_well_rotary.yaml",
                        ["simulation.integrator.method=lsoda", "operation.mode=drilling",
                         "bit_rock.model=detournay", "top_drive.control=pi"], LSODA_DURATION),
}
CASES = {name: (plan, UNLUMPED + overrides, duration)
         for name, (plan, overrides, duration) in CASES.items()}
# the default mesh (lump_short_components: true): the plans with short components
LUMPED_CASES: dict[str, tuple[str, list[str], float]] = {
    "hw_drilling_lumped": (HW, ["operation.mode=drilling"], DURATION),
    "hw_sliding_lumped": (HW, ["operation.mode=sliding"], DURATION),
    "hw_implicit_lumped": (HW, ["simulation.integrator.method=implicit",
                                "operation.mode=drilling"], DURATION),
    "build_and_hold_lumped": ("build_and_hold_well.yaml", [], DURATION),
}
CASES.update(LUMPED_CASES)

NEEDS_SHARED = {"volve_f9a"}

# the environment of a golden run: numba compiles for the generic x86-64 CPU (no FMA,
# 128-bit vectors; numba keys its cache by CPU name, so these kernels sit beside the
# host's), and numpy's run-time dispatch to AVX2/AVX-512 loops is off
PORTABLE_ENV = {
    "NUMBA_CPU_NAME": "generic",
    "NUMBA_CPU_FEATURES": "",
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
}


def run_portable(names: list[str], out_dir: Path, timeout: float = 1800.0):
    """Run golden cases with `PORTABLE_ENV` (scripts/make_golden.py) into `out_dir`.

    A kernel compiled inside a process can differ in the last bit from the same kernel
    loaded from numba's cache (tests/conftest.py), so a first subprocess runs every case
    for 0.2 s to fill the cache and a second, loading every kernel from it, runs them.
    """
    import os
    import subprocess
    import sys

    env = {**os.environ, **PORTABLE_ENV, "DRILLSIM_GOLDEN_PORTABLE": "1"}
    script = str(ROOT / "scripts" / "make_golden.py")
    subprocess.run([sys.executable, script, "--warm", *names], env=env, cwd=ROOT,
                   capture_output=True, text=True, timeout=timeout, check=False)
    return subprocess.run([sys.executable, script, "--out", str(out_dir), *names], env=env,
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def run_case(name: str, output: Path):
    """Run one case into `output` (overwritten)."""
    from drillsim.config.loader import load_plan
    from drillsim.simulation import run

    plan, overrides, duration = CASES[name]
    loaded = load_plan(CONFIGS / plan, SHORT + overrides)
    return run(loaded, output, overwrite=True, duration=duration)


def datasets(path: Path) -> dict:
    """Every dataset of an HDF5 file by its path, as numpy arrays."""
    import h5py

    found = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                found[name] = obj[()]
        f.visititems(visit)
    return found
