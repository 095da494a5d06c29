"""`drillsim init` (issue 14 part 4): the starter plan is generated from the schema,
names every field, validates and runs in both unit systems, and refuses to overwrite."""

from __future__ import annotations

import math

import pytest
import yaml

from drillsim import api
from drillsim.config.schema import WellPlan
from drillsim.config.schemainfo import node_for
from drillsim.config.template import STARTER, plan_template
from tests.cli_runner import invoke_cli


def schema_field_names(model=WellPlan, seen=None) -> set[str]:
    """Every field name of the schema, through nested models, lists and unions."""
    seen = set() if seen is None else seen
    names = set()
    for name, info in model.model_fields.items():
        names.add(name)
        for sub in node_for(info.annotation).models() or (
                node_for(info.annotation).item.models() if node_for(info.annotation).item
                else []):
            if sub not in seen:
                seen.add(sub)
                names |= schema_field_names(sub, seen)
    return names


@pytest.mark.parametrize("units", ["si", "field"])
def test_every_schema_field_is_in_the_plan(units):
    text = plan_template(units)
    keys = {line.lstrip(" #-").split(":")[0] for line in text.splitlines()
            if ":" in line and not line.lstrip(" #-").startswith(("drillsim", "Every"))}
    missing = schema_field_names() - keys
    assert not missing, f"fields not written by drillsim init: {sorted(missing)}"


def test_si_plan_is_the_schema_defaults_exactly(tmp_path):
    """Read back, the SI plan equals the starter values with every schema default."""
    path = invoke_init(tmp_path, "si")
    loaded = api.load(path).plan
    assert loaded == WellPlan.model_validate(STARTER)


def test_field_plan_writes_field_units_and_reads_back_the_same_plan(tmp_path):
    path = invoke_init(tmp_path, "field")
    text = path.read_text()
    for unit in ('ft"', 'in"', 'ppg"', 'klbf"', 'gpm"', 'lb/ft"'):
        assert unit in text, unit
    field = api.load(path).plan.model_dump()
    si = WellPlan.model_validate(STARTER).model_dump()
    assert_close(field, si)


def assert_close(a, b, path="plan"):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for key in a:
            assert_close(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            assert_close(x, y, f"{path}.{k}")
    elif isinstance(a, float) and isinstance(b, float):
        # 7 significant digits in field units
        assert math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-12), f"{path}: {a} != {b}"
    else:
        assert a == b, path


def invoke_init(tmp_path, units):
    path = tmp_path / f"starter_{units}.yaml"
    result = invoke_cli(["init", path, "--units", units])
    assert "wrote" in result.stderr
    yaml.safe_load(path.read_text())  # plain YAML
    return path


@pytest.mark.parametrize("units", ["si", "field"])
def test_written_plan_validates_and_runs(tmp_path, units):
    path = invoke_init(tmp_path, units)
    assert "valid" in invoke_cli(["validate", path]).stdout
    out = tmp_path / "starter.h5"
    invoke_cli(["run", path, "-o", out, "--duration", "0.05", "--quiet"])
    assert out.is_file()


def test_an_existing_file_is_refused_without_overwrite(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("my plan\n")
    result = invoke_cli(["init", path], code=2)
    assert "exists" in result.stderr and "--overwrite" in result.stderr
    assert path.read_text() == "my plan\n"
    invoke_cli(["init", path, "--overwrite"])
    assert "drillsim init" in path.read_text()


def test_bad_options_exit_2(tmp_path):
    invoke_cli(["init", tmp_path / "x.yaml", "--units", "metric"], code=2)
    invoke_cli(["init", tmp_path / "missing" / "x.yaml"], code=2)
    with pytest.raises(Exception, match="units"):
        api.init(tmp_path / "y.yaml", units="imperial")


def test_comments_give_unit_and_source_of_defaults():
    text = plan_template("si")
    line = next(x for x in text.splitlines() if x.strip().startswith("hook_mass:"))
    assert "kg" in line and "default 20000.0 kg" in line and "schema.py Rig" in line
    line = next(x for x in text.splitlines() if x.strip().startswith("contact_stiffness:"))
    assert "MODEL.md 4" in line


def test_programs_and_replay_are_described(tmp_path):
    """A mapping field (operation.replay.columns) once made `drillsim init` an internal
    error; the program's phases and the replay's keys are in the plan, commented out."""
    text = plan_template("si")
    for key in ("# program:", "# replay:", "# columns: {}", "# max_gap: 60.0", "# duration:"):
        assert key in text, key
    done = invoke_cli(["init", str(tmp_path / "p.yaml")])
    assert done.exit_code == 0
