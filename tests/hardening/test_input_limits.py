"""Issue 18.5 and the input rows of 18.11: hostile plan, study and --set text is refused
with exit code 2 before it is expanded (drillsim.config.yamlpos.limit_problem,
drillsim.config.loader.MAX_INPUT_BYTES).

A 400-byte plan of nested aliases named 10**9 values and drove the memory up until the
process was killed; 10,000-deep nesting and a 400-digit integer gave exit 1 with
"internal error"; /dev/zero or a sparse 2 GB file as the plan read for ever.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading

import pytest

from drillsim.config.yamlpos import MAX_DEPTH, MAX_NODES
from tests.cli_runner import invoke_cli
from tests.hardening.conftest import HORIZONTAL

PLAN = HORIZONTAL.read_text()


def alias_bomb(levels: int = 9, fan: int = 9) -> str:
    """`levels` lists of `fan` aliases of the one before: fan**levels values."""
    lines = ["a0: &a0 [" + ", ".join(["x"] * fan) + "]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * fan) + "]")
    return "\n".join(lines) + "\n"


def flow_bomb(levels: int = 9, fan: int = 9) -> str:
    """The same as one flow sequence (a --set value)."""
    parts = ["&a0 [" + ", ".join(["1"] * fan) + "]"]
    for i in range(1, levels):
        parts.append(f"&a{i} [" + ", ".join([f"*a{i - 1}"] * fan) + "]")
    return "[" + ", ".join(parts) + "]"


def _plan_with(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_bomb_is_small_and_would_expand_far_beyond_the_limit():
    assert len(alias_bomb()) < 500 and 9 ** 9 > 1000 * MAX_NODES


def test_an_alias_bomb_in_a_plan_is_refused(tmp_path):
    bomb = "x-bomb:\n" + "".join("  " + line + "\n" for line in alias_bomb().splitlines())
    plan = _plan_with(tmp_path, "bomb.yaml", bomb + PLAN)
    result = invoke_cli(["validate", plan], code=2)
    assert "expands to more than" in result.stderr and "aliases" in result.stderr


def test_an_alias_bomb_in_a_set_value_is_refused():
    result = invoke_cli(["validate", HORIZONTAL, "--set",
                         f"operation.surface_rpm={flow_bomb()}"], code=2)
    assert "--set operation.surface_rpm=" in result.stderr
    assert "expands to more than" in result.stderr


def test_an_alias_bomb_in_a_study_file_is_refused(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(f"base: {HORIZONTAL}\noutput: out\n" + "x-bomb:\n"
                     + "".join("  " + line + "\n" for line in alias_bomb().splitlines())
                     + "grid:\n  operation.surface_rpm: [60, 80]\n")
    result = invoke_cli(["sweep", study], code=2)
    assert "expands to more than" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_bomb_in_a_grid_value_of_a_study_is_refused(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(f"base: {HORIZONTAL}\noutput: out\n"
                     f"grid:\n  operation.surface_rpm: {flow_bomb()}\n")
    result = invoke_cli(["sweep", study], code=2)
    assert "expands to more than" in result.stderr


def test_a_hostile_plan_stays_under_200_mb(tmp_path, drillsim_exe):
    """The peak resident memory of `drillsim validate` on the bomb (a child of a small
    wrapper, which reports its children's peak), under an address-space cap so that a
    regression fails this test instead of the machine."""
    bomb = "x-bomb:\n" + "".join("  " + line + "\n" for line in alias_bomb().splitlines())
    plan = _plan_with(tmp_path, "bomb.yaml", bomb + PLAN)
    wrapper = ("import json, resource, subprocess, sys\n"
               "cap = 3 * 1024 ** 3\n"
               "def limit():\n"
               "    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))\n"
               "done = subprocess.run(sys.argv[1:], capture_output=True, text=True,\n"
               "                      preexec_fn=limit)\n"
               "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss\n"
               "print(json.dumps({'code': done.returncode, 'peak_kb': peak,\n"
               "                  'stderr': done.stderr}))\n")
    done = subprocess.run([sys.executable, "-c", wrapper, str(drillsim_exe), "validate",
                           str(plan)], capture_output=True, text=True, timeout=600,
                          check=False)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["code"] == 2, report["stderr"]
    assert report["peak_kb"] < 200 * 1024, report


def test_deep_nesting_is_refused(tmp_path):
    for depth in (MAX_DEPTH + 1, 10_000):
        text = PLAN + "x-deep: " + "[" * depth + "]" * depth + "\n"
        result = invoke_cli(["validate", _plan_with(tmp_path, "deep.yaml", text)], code=2)
        assert "nested more than" in result.stderr
    deep_map = PLAN + "x-deep:\n" + "".join("  " * (i + 1) + f"k{i}:\n" for i in range(100))
    result = invoke_cli(["validate", _plan_with(tmp_path, "deepmap.yaml", deep_map)], code=2)
    assert "nested more than" in result.stderr


def test_huge_integers_are_refused(tmp_path):
    text = PLAN.replace("surface_rpm: 60", "surface_rpm: " + "9" * 400)
    result = invoke_cli(["validate", _plan_with(tmp_path, "bigint.yaml", text)], code=2)
    assert "400 digits" in result.stderr
    result = invoke_cli(["validate", HORIZONTAL, "--set",
                         "operation.surface_rpm=" + "9" * 400], code=2)
    assert "400 digits" in result.stderr


def test_a_device_or_a_huge_sparse_file_as_the_plan_is_refused(tmp_path):
    result = invoke_cli(["validate", "/dev/zero"], code=2)
    assert "not a regular file" in result.stderr
    sparse = tmp_path / "sparse.yaml"
    with open(sparse, "wb") as handle:
        handle.truncate(2 * 1024 ** 3)  # 2 GB of holes: no disk used
    result = invoke_cli(["validate", sparse], code=2)
    assert "larger than" in result.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX FIFOs")
def test_a_fifo_as_the_plan_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "plan.yaml"
    os.mkfifo(fifo)
    answer: list = []
    worker = threading.Thread(target=lambda: answer.append(
        invoke_cli(["validate", fifo], code=2)), daemon=True)
    worker.start()
    worker.join(120)
    if worker.is_alive():  # unblock the reader before failing
        with open(fifo, "w") as handle:
            handle.write("")
        worker.join(60)
        pytest.fail("validate waited for a writer on the FIFO")
    assert answer and "not a regular file" in answer[0].stderr


def test_a_normal_plan_is_well_inside_the_limits():
    invoke_cli(["validate", HORIZONTAL])
