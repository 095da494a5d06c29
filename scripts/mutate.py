#!/usr/bin/env python
"""Mutation check: plant known bugs one at a time and see which tests catch them.

Each mutation is (file, exact original snippet, replacement). For each, the repository
is copied to a temporary folder (without .git, .venv and HDF5 files), the snippet is
replaced there, and a CI-sized selection of test files runs against the copy
(`python -m pytest -x -q FILE`, one run per file, with PYTHONPATH and the working
folder on the copy and an empty numba cache of its own via XDG_CACHE_HOME). The report
says, per mutation, which test of each file failed first, or that the file missed it.
An unmutated copy runs first: the selection must pass there, or nothing is measured.

The snippets are exact: when the code moves (a refactor), the script stops with the
mutation and file that no longer match, so that the list is updated rather than
silently measuring nothing.

Usage:  python scripts/mutate.py [--only NAME ...] [--files FILE ...] [--markdown OUT.md]
        [--stop-at-first]   (per mutation, stop at the first file that catches it)
Uses the Python it is run with (the project's venv).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    name: str
    bug: str
    file: str
    original: str
    replacement: str


MUTATIONS = [
    Mutation("polar_moment_pi_16", "polar moment pi/16 instead of pi/32",
             "drillsim/params.py",
             "    polar = np.pi / 32 * (od**4 - bore**4)\n",
             "    polar = np.pi / 16 * (od**4 - bore**4)\n"),
    Mutation("no_buoyancy", "buoyancy dropped (W_b = W_air)",
             "drillsim/params.py",
             "    weight_buoyed = weight_air * (1.0 - rho_f / rho)\n",
             "    weight_buoyed = weight_air * 1.0\n"),
    Mutation("curvature_sign", "curvature term T da with the wrong sign in the dynamic "
             "soft-string normal force",
             "drillsim/kernels/normal_force.py",
             "    b = T * dinc - W * sin_inc\n",
             "    b = -T * dinc - W * sin_inc\n"),
    Mutation("static_in_slip", "static instead of kinetic coefficient while slipping "
             "(resultant friction element)",
             "drillsim/kernels/friction.py",
             "        Fa = mu_k * N * ga\n        Ft = mu_k * N * gt\n",
             "        Fa = mu_s * N * ga\n        Ft = mu_s * N * gt\n"),
    Mutation("no_internal_mud", "internal mud dropped from the axial mass",
             "drillsim/params.py",
             "    mass = mass_steel + mud_inside\n",
             "    mass = mass_steel + 0.0 * mud_inside\n"),
    Mutation("contact_radius_body", "contact radius of the pipe body, not the tool joint",
             "drillsim/params.py",
             "                contact_radius = float(component.tool_joint_od) / 2\n",
             "                contact_radius = od / 2\n"),
    Mutation("agitator_sign", "agitator force applied uphole (wrong sign on the node)",
             "drillsim/kernels/assembly.py",
             "- NP[NP_CH, i] * v + NP[NP_AG, i] * f_ag\n",
             "- NP[NP_CH, i] * v - NP[NP_AG, i] * f_ag\n"),
    Mutation("threshold_kinetic_in_band", "threshold law: the kinetic instead of the static "
             "level below the threshold speed (resultant)",
             "drillsim/kernels/friction_laws.py",
             "        hold = math.sqrt(ha * ha + ht * ht)\n        if hold <= cap:\n",
             "        hold = math.sqrt(ha * ha + ht * ht)\n        cap = mu_k * N\n"
             "        if hold <= cap:\n"),
]

# CI-sized: the verification tier, the agitator and drilling machinery
TEST_FILES = [
    "tests/verification/test_sections.py",
    "tests/verification/test_torque_drag.py",
    "tests/verification/test_friction_element.py",
    "tests/verification/test_friction_laws.py",
    "tests/verification/test_modes.py",
    "tests/verification/test_dynamics.py",
    "tests/agitator/test_agitator_in_run.py",
    "tests/machinery/test_drilling.py",
]

IGNORE = shutil.ignore_patterns(".git", ".venv", "__pycache__", ".pytest_cache", "*.h5",
                                "runs", "out", "*.png")


def copy_repository(target: Path) -> Path:
    repo = target / "repo"
    shutil.copytree(ROOT, repo, ignore=IGNORE)
    return repo


def apply(repo: Path, mutation: Mutation) -> None:
    path = repo / mutation.file
    text = path.read_text()
    count = text.count(mutation.original)
    if count != 1:
        raise SystemExit(
            f"mutation {mutation.name}: the snippet occurs {count} times in {mutation.file} "
            f"(expected exactly once); update MUTATIONS in scripts/mutate.py:\n"
            f"{mutation.original!r}")
    path.write_text(text.replace(mutation.original, mutation.replacement))


def environment(repo: Path, cache: Path) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT", "PYTHONPATH")}
    env.update(PYTHONPATH=str(repo), XDG_CACHE_HOME=str(cache))
    return env


def check_copy_is_imported(repo: Path, env: dict) -> None:
    done = subprocess.run([sys.executable, "-c", "import drillsim; print(drillsim.__file__)"],
                          cwd=repo, env=env, capture_output=True, text=True, check=False)
    where = Path(done.stdout.strip()).resolve()
    if done.returncode != 0 or not where.is_relative_to(repo.resolve()):
        raise SystemExit(f"the copy is not what Python imports ({where}): {done.stderr}")


FAILED = re.compile(r"^(?:FAILED|ERROR) (\S+)", re.MULTILINE)


def run_file(repo: Path, env: dict, test_file: str) -> tuple[str, str]:
    """('pass' | 'caught' | 'error', first failing test id or message)."""
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-rfE",
         test_file], cwd=repo, env=env, capture_output=True, text=True, check=False,
        timeout=3600)
    if done.returncode == 0:
        return "pass", ""
    found = FAILED.search(done.stdout)
    if done.returncode == 1 and found:
        return "caught", found.group(1).split("::", 1)[-1]
    tail = (done.stdout + done.stderr).strip().splitlines()[-5:]
    return "error", f"exit {done.returncode}: " + " | ".join(tail)


def run_selection(mutation: Mutation | None, files: list[str], stop_at_first: bool) -> dict:
    with tempfile.TemporaryDirectory(prefix="drillsim-mutate-") as tmp:
        repo = copy_repository(Path(tmp))
        if mutation is not None:
            apply(repo, mutation)
        env = environment(repo, Path(tmp) / "cache")
        check_copy_is_imported(repo, env)
        results = {}
        for test_file in files:
            t0 = time.perf_counter()
            status, detail = run_file(repo, env, test_file)
            results[test_file] = (status, detail, time.perf_counter() - t0)
            label = mutation.name if mutation else "unmutated"
            print(f"  {label}: {test_file}: {status} {detail}", file=sys.stderr, flush=True)
            if stop_at_first and status == "caught":
                break
        return results


def markdown(baseline: dict, table: dict[str, dict], files: list[str]) -> str:
    short = [Path(f).stem.removeprefix("test_") for f in files]
    lines = ["| planted bug | caught | first failing test per file |", "|---|---|---|"]
    for m in MUTATIONS:
        if m.name not in table:
            continue
        results = table[m.name]
        caught = [f for f in files if results.get(f, ("",))[0] == "caught"]
        cells = "; ".join(f"{s}: `{results[f][1]}`" for f, s in zip(files, short)
                          if f in results and results[f][0] == "caught")
        missed = [s for f, s in zip(files, short) if f in results and results[f][0] == "pass"]
        if missed:
            cells += f" (missed by: {', '.join(missed)})"
        lines.append(f"| {m.bug} (`{m.name}`) | {'yes' if caught else '**NO**'} "
                     f"({len(caught)}/{len(results)} files) | {cells} |")
    ok = all(v[0] == "pass" for v in baseline.values())
    lines.append("")
    lines.append(f"Unmutated copy: {'every selected file passes' if ok else 'FAILURES'} "
                 f"({', '.join(short)}).")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="mutation names (default: all)")
    parser.add_argument("--files", nargs="*", help="test files (default: the CI selection)")
    parser.add_argument("--markdown", type=Path, help="also write the table to this file")
    parser.add_argument("--stop-at-first", action="store_true",
                        help="per mutation, stop at the first file that catches it")
    args = parser.parse_args()
    files = args.files or TEST_FILES
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    unknown = set(args.only or ()) - {m.name for m in MUTATIONS}
    if unknown:
        raise SystemExit(f"unknown mutation(s) {sorted(unknown)}; "
                         f"choose from {[m.name for m in MUTATIONS]}")
    # every snippet must still match before anything long runs
    with tempfile.TemporaryDirectory() as tmp:
        for m in chosen:
            target = Path(tmp) / m.name / m.file
            target.parent.mkdir(parents=True)
            shutil.copy(ROOT / m.file, target)
            apply(Path(tmp) / m.name, m)
    baseline = run_selection(None, files, stop_at_first=False)
    if any(v[0] != "pass" for v in baseline.values()):
        print(markdown(baseline, {}, files))
        raise SystemExit("the unmutated copy fails the selection: fix that first")
    table = {m.name: run_selection(m, files, args.stop_at_first) for m in chosen}
    report = markdown(baseline, table, files)
    print(report)
    if args.markdown:
        args.markdown.write_text(report + "\n")
    missed = [m.name for m in chosen
              if not any(v[0] == "caught" for v in table[m.name].values())]
    if missed:
        print(f"NOT CAUGHT: {', '.join(missed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
