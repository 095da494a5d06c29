"""Fuzzing grown to hostile input (issue 18): plans with alias graphs, deep nesting and
huge integers at random places, random --set values of the same kinds, and field files
and plan paths that are devices, FIFOs, folders or symlinks. The checks are those of
the plan and field-data fuzzing (tests/hardening/test_fuzz_plans.check_plan and
test_fuzz_fielddata.check_file): a DrillsimError with exit code 2 and well-formed
problems, or a valid result; never another exception, never a hang.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from drillsim.config.loader import load_plan
from drillsim.config.yamlpos import MAX_DEPTH, MAX_INTEGER_DIGITS
from drillsim.errors import ConfigError
from tests.hardening.conftest import CONFIGS, FIELDDATA
from tests.hardening.test_fuzz_fielddata import check_file
from tests.hardening.test_fuzz_plans import SETTINGS, check_plan

PLAN = (CONFIGS / "horizontal_well.yaml").read_text()
PLAN_LINES = PLAN.splitlines()
N_PLANS = 120
N_SET = 60


@st.composite
def alias_graphs(draw) -> str:
    """Anchored lists, each repeating earlier anchors: from a few values to 10**12."""
    levels = draw(st.integers(1, 14))
    fan = draw(st.integers(1, 12))
    lines = ["  l0: &l0 [" + ", ".join(["1"] * fan) + "]"]
    for i in range(1, levels):
        refs = [f"*l{draw(st.integers(0, i - 1))}" for _ in range(fan)]
        lines.append(f"  l{i}: &l{i} [" + ", ".join(refs) + "]")
    if draw(st.booleans()):  # a mapping merge of an anchored mapping too
        lines.append("  m: &m {a: *l0, b: *l0}")
        lines.append("  n: {<<: *m, c: *l0}")
    return "x-aliases:\n" + "\n".join(lines) + "\n"


def nested(depth: int, flow: bool) -> str:
    if flow:
        return "[" * depth + "1" + "]" * depth
    return "{a: " * depth + "1" + "}" * depth


@st.composite
def hostile_plans(draw) -> str:
    kind = draw(st.sampled_from(["aliases", "nesting", "integer", "alias value"]))
    if kind == "aliases":
        return draw(alias_graphs()) + PLAN
    if kind == "nesting":
        depth = draw(st.sampled_from([MAX_DEPTH - 2, MAX_DEPTH, MAX_DEPTH + 1, 200, 3000]))
        return PLAN + f"x-deep: {nested(depth, draw(st.booleans()))}\n"
    if kind == "integer":
        digits = draw(st.sampled_from([20, MAX_INTEGER_DIGITS, MAX_INTEGER_DIGITS + 1, 400,
                                       4000]))
        number = "9" * digits
        index = draw(st.integers(0, len(PLAN_LINES) - 1))
        lines = list(PLAN_LINES)
        line = lines[index]
        for old in ("60", "20", "30", "0.09718", "1100", "1500", "150"):
            if old in line:
                lines[index] = line.replace(old, number, 1)
                break
        return "\n".join(lines) + "\n"
    # an alias used as the value of a real key: the anchored list where a number goes
    graph = draw(alias_graphs())
    last = graph.strip().splitlines()[-1].split(":")[0].strip()
    if last in ("m", "n"):
        last = "l0"
    return graph + PLAN.replace("surface_rpm: 60", f"surface_rpm: *{last}")


@settings(max_examples=N_PLANS, **SETTINGS)
@given(text=hostile_plans())
def test_hostile_plans(text, plan_folder):
    check_plan(text, plan_folder)


@settings(max_examples=N_SET, **SETTINGS)
@given(value=st.one_of(
    alias_graphs().map(lambda g: "{" + ", ".join(
        line.strip() for line in g.splitlines()[1:] if not line.strip().startswith("n:"))
        + "}"),
    st.integers(0, 4000).map(lambda n: "9" * max(n, 1)),
    st.integers(1, 3000).map(lambda d: nested(d, True))))
def test_hostile_set_values(value, plan_folder):
    check_plan(PLAN, plan_folder, set_=[f"operation.surface_rpm={value}"])


# --------------------------------------------------------------------------- paths
def _special_paths(folder: Path, suffix: str = ".csv") -> dict[str, Path]:
    """Devices, a FIFO, a folder and symlinks (to a good log, to nothing, to itself)."""
    found = {"dev_null": Path("/dev/null"), "dev_zero": Path("/dev/zero")}
    found["fifo"] = folder / f"fifo{suffix}"
    os.mkfifo(found["fifo"])
    found["folder"] = folder / f"folder{suffix}"
    found["folder"].mkdir()
    found["symlink"] = folder / f"link_to_log{suffix}"
    found["symlink"].symlink_to(FIELDDATA / "twin_drilling_log.csv")
    found["dangling symlink"] = folder / f"dangling{suffix}"
    found["dangling symlink"].symlink_to(folder / "nowhere.csv")
    found["symlink loop"] = folder / f"loop{suffix}"
    found["symlink loop"].symlink_to(found["symlink loop"])
    return found


SPECIAL = ["dev_null", "dev_zero", "fifo", "folder", "symlink", "dangling symlink",
           "symlink loop"]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX special files")
@pytest.mark.parametrize("name", SPECIAL)
@pytest.mark.parametrize("suffix", [".csv", ".las"])
def test_special_field_files(tmp_path, name, suffix):
    path = _special_paths(tmp_path, suffix)[name]
    outcome = check_file(path)
    if name == "symlink" and suffix == ".csv":
        assert outcome == "read, observations"  # a symlink to a good file is that file
    elif name != "symlink":
        assert outcome.startswith("refused"), outcome


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX special files")
@pytest.mark.parametrize("name", SPECIAL)
def test_special_plan_paths(tmp_path, name):
    path = _special_paths(tmp_path)[name]
    if name == "symlink":
        path = tmp_path / "plan_link.yaml"
        path.symlink_to(CONFIGS / "horizontal_well.yaml")
        assert load_plan(path).plan.name  # a symlink to a plan is that plan
        return
    with pytest.raises(ConfigError) as caught:
        load_plan(path)
    assert caught.value.exit_code == 2 and str(caught.value).strip()


def test_the_hostile_strategies_produce_what_they_say():
    """The bomb really is one: a document of 14 levels of 12 aliases, refused by the
    loader, not by PyYAML (which builds it by reference, cheaply)."""
    graph = "x:\n" + "".join(f"  l{i}: &l{i} [" + ", ".join(
        [f"*l{i - 1}"] * 12 if i else ["1"] * 12) + "]\n" for i in range(14))
    assert yaml.safe_load(graph)["x"]["l13"]  # PyYAML alone: fine, shared references
    with pytest.raises(ConfigError, match="expands to more than"):
        from drillsim.config.loader import load_plan_text

        load_plan_text(graph + PLAN)
