"""Fuzzing the well-plan loader (issue 7.1): every generated plan either validates or
fails with ConfigError (exit code 2) whose problems each carry a message and, when they
concern a key of the file, its dotted path; never an unhandled exception.

Plans come from five strategies, all derandomized so that CI sees the same cases:
mutations of the shipped plans, a minimal plan and a kitchen-sink plan (wrong types,
out-of-range values, random unit strings, missing, extra and misspelt keys, huge and
tiny numbers, shuffled and duplicated list items, cut-off files); single changes that are
never valid, whose path the problems must name; random structures with plan-like keys;
random YAML-ish text; and random ``--set`` overrides. A plan that loads goes through
`api.validate`, `api.torque_and_drag` and the set-up of a run (model and solver), each
of which must return or raise a DrillsimError. A smaller set goes through the real CLI
(`drillsim validate`). The cases the fuzzing found are kept at the end as examples.
"""

from __future__ import annotations

import copy
import math
from collections import Counter
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from drillsim import api, simulation
from drillsim.cli import app
from drillsim.config.loader import load_plan_text
from drillsim.errors import ConfigError, DrillsimError

CONFIGS = Path(__file__).resolve().parents[2] / "configs"

# every component type, a survey file, a force table, the induction drive with soft
# torque, detournay bit-rock and LSODA: the plan that reaches most of the schema
KITCHEN_SINK = """\
name: kitchen sink
description: every component type
trajectory:
  survey_file: survey.csv
wellbore:
  - {type: cased, bottom_md: 700, inner_diameter: "8.835 in"}
  - {type: open, bottom_md: 1800, diameter: "8.5 in", friction: {static: 0.3, kinetic: 0.25}}
fluid: {density: "1.2 sg", viscosity: "15 cP"}
material: {youngs_modulus: "207 GPa", shear_modulus: "79.3 GPa", density: 7850}
string:
  - {type: drill_pipe, length: 1200, od: "5 in", id: "4.276 in", linear_mass: "21.9 lb/ft", tool_joint_od: "6.625 in", name: dp}
  - {type: hwdp, length: 300, od: "5 in", id: "3 in", linear_mass: "49.3 lb/ft"}
  - {type: shock_tool, length: 5, od: "6.5 in", id: "2.5 in", stiffness: "2e6 N/m"}
  - {type: agitator, length: 6, od: "6.75 in", id: 0.0714, linear_mass: 150, force_table: agitator_force_table.csv}
  - {type: collar, length: 250, od: "6.5 in", id: "2.8125 in"}
  - {type: stabilizer, od: "6.5 in", id: "2.8125 in", blade_diameter: "8.5 in"}
  - {type: mud_motor, length: 8, od: "6.75 in", id: 0.0714, linear_mass: 150, efficiency: 0.8, stall_pressure: "600 psi"}
  - {type: bit, diameter: "8.5 in", mass: 60}
bit_rock: {model: detournay, undulation_amplitude: "1 mm", undulation_lobes: 3}
top_drive: {model: induction, control: soft_torque, rated_power: "800 hp", torque_limit: "40 kN*m"}
rig: {block_weight: "300 kN", hook_mass: "20 t"}
operation:
  mode: drilling
  surface_rpm: 80
  flow_rate: "500 gpm"
  wob_setpoint: "50 kN"
  autodriller: {wob_gain: 1e-6, max_feed_rate: "30 m/h"}
simulation:
  duration: 5
  segment_length: "100 ft"
  integrator: {method: lsoda, rtol: 1e-5}
  output: {interval: 0.02}
  friction_coupling: independent
"""

# examples per strategy; the total is checked at the end of the module (>= 2000)
N_MUTATED = 1300
N_TARGETED = 200
N_STRUCTURES = 350
N_TEXT = 200
N_OVERRIDES = 250
N_CLI = 50
MIN_TOTAL = 2000

COUNTS: Counter = Counter()

SETTINGS = {
    "deadline": None,
    "derandomize": True,  # the same cases on every CI run
    "database": None,
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large,
                              HealthCheck.filter_too_much],
}

BASE_NAMES = ("horizontal_well", "horizontal_well_rotary", "vertical_well",
              "build_and_hold_well", "twin_well")
BASES: dict[str, dict] = {n: yaml.safe_load((CONFIGS / f"{n}.yaml").read_text())
                          for n in BASE_NAMES}
BASES["kitchen_sink"] = yaml.safe_load(KITCHEN_SINK)
BASES["minimal"] = {
    "trajectory": {"survey": {"md": [0, 1000], "inclination": [0, 0], "azimuth": [0, 0]}},
    "wellbore": [{"type": "open", "bottom_md": 1000, "diameter": 0.2159}],
    "string": [{"type": "drill_pipe", "length": 990, "od": 0.127, "id": 0.1086},
               {"type": "bit", "diameter": 0.2159}],
    "operation": {"mode": "rotating_off_bottom"},
}

# --------------------------------------------------------------------------- values
UNITS = [
    "m", "ft", "in", "mm", "km", "cm", "deg", "rad", "deg/30m", "deg/100ft", "deg/30 m",
    "kg/m", "lb/ft", "kg", "lb", "t", "kg/m**3", "ppg", "sg", "SG", "g/cm**3", "cP",
    "Pa*s", "Pa", "psi", "bar", "MPa", "GPa", "N", "kN", "MN", "klbf", "lbf", "N*m",
    "kN*m", "ft*lbf", "ftlbf", "s", "min", "h", "ms", "m/s", "m/h", "ft/h", "rpm",
    "rad/s", "Hz", "gpm", "bpm", "L/min", "m**3/s", "N/m", "kg*m**2", "W", "kW", "hp",
    "degC", "degF", "K", "percent", "dimensionless", "1/s", "Hz/gpm", "N/(m**3/s)**2",
    "Pa*s/m**3", "gal", "m**3", "N*m*s/rad", "N*s/m**2", "m/N/rad",
]
BAD_UNITS = [
    "", " ", "furlong/fortnight", "parsec", "m m", "in in", "/", "**", "m**", "1/0",
    "kN*", "(m", "m)", "ß", "\x00", "m^2", "m²", "µm", "e", "j", "nan", "inf", "m ** 1000",
    "m**-1", "m**0.5", "[1, 2]", "{}", ";", "__class__", "m/0", "0 m", "* m", "m*", "--",
    "e+", "10**400", "2**10000", "1e400", "1e-400", "(1+2j)", "deg/0m", "deg/30", "/30m",
    "m\nft", "%", "delta_degC", "kelvin/degC", "rpm*rpm", "mile/hour", "dog",
]
NUMBER_TEXT = [
    "0", "-0", "1", "-1", "0.5", ".5", "5.", "1e3", "1E-3", "1e308", "1e309", "-1e309",
    "1e-320", "5e-324", "1e-400", "nan", "NaN", "inf", "-inf", "0x10", "1_000", "1,5",
    "10**400", "2**10000", "1/3", "(2)", "--1", "+3", "", "1e", "e1", "3 4",
]
EXTREMES = [0, -0.0, 1, -1, 1e-300, 5e-324, 1e300, 1.7976931348623157e308, -1e300, 10**30,
            -(10**30), 2**64, 2**1000, 1e-9, 1e9, math.nan, math.inf, -math.inf]
TRICKY_TEXT = [
    "", " ", "\t", "null", "~", "yes", "no", "true", "True", "NaN", ".nan", ".inf",
    "drill_pipe", "bit", "open", "cased", "fixed", "lsoda", "drilling", "sliding",
    "lsoda ", "DRILLING", "Bit", "\x00", "a\x00b", "/dev/null", "/", ".", "..", "~/x",
    "../../../../etc/passwd", "x" * 300, "survey.csv", "agitator_force_table.csv",
    "nonexistent.csv", "\u202e", "é", "𝔘𝔫𝔦𝔠𝔬𝔡𝔢", "-", "- a", "{", "[", "*a", "&a",
    "!!python/object:os.system", "1 2 3",
]

numbers = st.one_of(
    st.integers(min_value=-(10**40), max_value=10**40),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e4, max_value=1e4),
    st.sampled_from(EXTREMES),
)


@st.composite
def unit_strings(draw) -> str:
    number = draw(st.one_of(st.sampled_from(NUMBER_TEXT), numbers.map(repr)))
    unit = draw(st.one_of(st.sampled_from(UNITS), st.sampled_from(BAD_UNITS),
                          st.text(max_size=6)))
    sep = draw(st.sampled_from([" ", "", "  ", "\t"]))
    return f"{number}{sep}{unit}"


scalars = st.one_of(
    numbers,
    st.booleans(),
    st.none(),
    st.text(max_size=12),
    st.sampled_from(TRICKY_TEXT),
    unit_strings(),
)
values = st.one_of(
    scalars,
    st.lists(scalars, max_size=5),
    st.dictionaries(st.text(max_size=8), scalars, max_size=3),
)

# --------------------------------------------------------------------------- mutations
PLAN_KEYS = sorted({
    "name", "description", "trajectory", "wellbore", "fluid", "material", "string",
    "bit_rock", "top_drive", "rig", "operation", "simulation", "survey", "survey_file",
    "sections", "md", "inclination", "azimuth", "vertical", "hold", "build", "turn", "rate",
    "to_inclination", "to_azimuth", "length", "type", "bottom_md", "inner_diameter",
    "diameter", "friction", "static", "kinetic", "density", "viscosity", "od", "id",
    "linear_mass", "tool_joint_od", "blade_diameter", "frequency", "force_amplitude",
    "force_table", "stiffness", "mass", "model", "control", "mode", "surface_rpm",
    "flow_rate", "wob_setpoint", "trip_speed", "bit_depth", "ramp_time", "autodriller",
    "duration", "segment_length", "integrator", "method", "dt", "force", "rtol", "atol",
    "output", "interval", "stick_band", "poles", "gear_ratio", "efficiency",
})


def _nodes(doc, prefix=()):
    """Every path of the document (the root included), in document order."""
    yield prefix
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from _nodes(value, prefix + (key,))
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            yield from _nodes(value, prefix + (i,))


def _get(doc, path):
    for part in path:
        doc = doc[part]
    return doc


def _is_scalar(value) -> bool:
    return not isinstance(value, (dict, list))


def _dotted(path) -> str:
    return ".".join(str(p) for p in path)


@st.composite
def near_miss_keys(draw, key: str) -> str:
    """A typo of a key: a character dropped or doubled, another case, a suffix."""
    how = draw(st.sampled_from(["drop", "double", "upper", "suffix", "space", "plural"]))
    if not key:
        return "x"
    i = draw(st.integers(0, len(key) - 1))
    return {
        "drop": key[:i] + key[i + 1:] or "x",
        "double": key[:i] + key[i] + key[i:],
        "upper": key.upper(),
        "suffix": key + "_m",
        "space": key + " ",
        "plural": key + "s",
    }[how]


@st.composite
def mutated_plans(draw):
    """(YAML text, targeted checks) from a valid plan changed in 1-4 places.

    A targeted check (dotted path, why) is a change that is invalid for sure; with a
    single change, some problem must name that path (or a parent or child of it)."""
    base_name = draw(st.sampled_from(sorted(BASES)))
    doc = copy.deepcopy(BASES[base_name])
    n = draw(st.integers(1, 4))
    targets: list[tuple[str, str]] = []
    for _ in range(n):
        paths = list(_nodes(doc))
        path = draw(st.sampled_from(paths))
        node = _get(doc, path)
        parent = _get(doc, path[:-1]) if path else None
        op = draw(st.sampled_from(["replace", "replace", "delete", "extra", "duplicate",
                                   "shuffle", "scale", "magnitude", "magnitude", "retype",
                                   "unit", "rename", "container"]))
        if op == "replace" and path:
            parent[path[-1]] = draw(values)
        elif op == "container" and path and _is_scalar(node):
            # a scalar given as a mapping or a list: never valid
            parent[path[-1]] = draw(st.one_of(
                st.lists(scalars, min_size=1, max_size=3),
                st.dictionaries(st.text(min_size=1, max_size=5), scalars, min_size=1,
                                max_size=2)))
            targets.append((_dotted(path), "container instead of a scalar"))
        elif op == "delete" and path:
            del parent[path[-1]]
        elif op == "extra" and isinstance(node, dict):
            key = draw(st.one_of(
                st.sampled_from(PLAN_KEYS),
                st.text(max_size=10),
                near_miss_keys(draw(st.sampled_from(sorted(node) or ["x"]))),
                st.just("zz_fuzz_extra"),
            ))
            if key == "zz_fuzz_extra":
                targets.append((_dotted(path + (key,)), "unknown key"))
            node[key] = draw(values)
        elif op == "rename" and path and isinstance(parent, dict):
            new = draw(near_miss_keys(str(path[-1])))
            if new not in parent:
                parent[new] = parent.pop(path[-1])
        elif op == "duplicate" and isinstance(node, list) and node:
            i = draw(st.integers(0, len(node) - 1))
            node.insert(draw(st.integers(0, len(node))), copy.deepcopy(node[i]))
        elif op == "shuffle" and isinstance(node, list):
            node[:] = draw(st.permutations(node))
        elif op == "scale" and path and _is_scalar(node):
            factor = draw(st.sampled_from([0, -1, 1e-300, 1e-12, 1e-3, 1e3, 1e12, 1e300,
                                           math.inf, math.nan]))
            if isinstance(node, (int, float)) and not isinstance(node, bool):
                try:
                    parent[path[-1]] = node * factor
                except OverflowError:
                    parent[path[-1]] = math.inf
            elif isinstance(node, str):
                head, _, unit = node.partition(" ")
                try:
                    parent[path[-1]] = f"{float(head) * factor!r} {unit}".strip()
                except ValueError:
                    pass
        elif op == "magnitude" and path and _is_scalar(node):
            # a value that passes the schema (same sign, same unit) but is far from usual
            exponent = draw(st.integers(-15, 15))
            mantissa = draw(st.floats(0.1, 10))
            if isinstance(node, (int, float)) and not isinstance(node, bool):
                parent[path[-1]] = math.copysign(mantissa * 10.0**exponent, node or 1.0)
            elif isinstance(node, str):
                head, _, unit = node.partition(" ")
                try:
                    number = math.copysign(mantissa * 10.0**exponent, float(head))
                    parent[path[-1]] = f"{number!r} {unit}".strip()
                except ValueError:
                    pass
        elif op == "retype" and path and _is_scalar(node):
            parent[path[-1]] = draw(st.sampled_from([
                str(node), [node], {"value": node}, bool(node) if node is not None else None,
                str(node).partition(" ")[0], f"{node} {node}",
            ]))
        elif op == "unit" and path and _is_scalar(node):
            head = str(node).partition(" ")[0]
            unit = draw(st.one_of(st.sampled_from(UNITS), st.sampled_from(BAD_UNITS)))
            parent[path[-1]] = f"{head} {unit}"
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=4096)
    if draw(st.integers(0, 9)) == 0:  # a broken file: cut short, or with a stray character
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.sampled_from(["", ":", "\t", "{", "- ", "]", "\x07", "'"]))
        targets = []  # the change may have been cut off
    return text, (targets if n == 1 else [])


@st.composite
def targeted_plans(draw):
    """(YAML text, [(dotted path, why)]) from a valid plan with one change that is never
    valid: a scalar given as a list or mapping, or an unknown key. Some problem must
    name that path."""
    doc = copy.deepcopy(BASES[draw(st.sampled_from(sorted(BASES)))])
    paths = [p for p in _nodes(doc) if p]
    if draw(st.booleans()):
        path = draw(st.sampled_from([p for p in paths if _is_scalar(_get(doc, p))]))
        _get(doc, path[:-1])[path[-1]] = draw(st.one_of(
            st.lists(scalars, max_size=3),
            st.dictionaries(st.text(min_size=1, max_size=5), scalars, max_size=2)))
        target = (_dotted(path), "container instead of a scalar")
    else:
        path = draw(st.sampled_from([()] + [p for p in paths
                                            if isinstance(_get(doc, p), dict)]))
        key = "zz_fuzz_" + draw(st.text(alphabet="abcxyz_0123", max_size=6))
        _get(doc, path)[key] = draw(values)
        target = (_dotted(path + (key,)), "unknown key")
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=4096), [target]


plan_keys = st.one_of(st.sampled_from(PLAN_KEYS), st.text(max_size=8), st.integers(-3, 3),
                      st.none(), st.booleans())
structures = st.recursive(
    scalars,
    lambda children: st.one_of(st.lists(children, max_size=4),
                               st.dictionaries(plan_keys, children, max_size=5)),
    max_leaves=25,
)


@st.composite
def random_structures(draw) -> str:
    """A YAML document of random shape: plan-like top-level sections with random
    contents, or any structure at all."""
    if draw(st.booleans()):
        doc = draw(st.fixed_dictionaries(
            {k: structures for k in draw(st.lists(
                st.sampled_from(["name", "trajectory", "wellbore", "string", "operation",
                                 "fluid", "simulation", "rig", "top_drive", "bit_rock"]),
                unique=True, max_size=10))}))
    else:
        doc = draw(structures)
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)


YAML_TOKENS = list(":-{}[],#&*!|>'\"%@`?\n\t .0123456789abcmnz_") + [
    "trajectory", "string", "wellbore", "operation", "type", "bit", "!!float", "!!binary",
    "!!python/name:os.system", "&a ", "*a", "<<: ", "---\n", "...\n", "\n  - ", ": ", "\n",
]
YAMLISH = st.lists(st.sampled_from(YAML_TOKENS), max_size=60).map("".join)


override_paths = st.one_of(
    st.sampled_from([
        "operation.surface_rpm", "operation.mode", "string.agitator.frequency",
        "string.bit.diameter", "string.0.od", "string.99.od", "string.-1.od", "wellbore.1",
        "wellbore.1.friction.kinetic", "trajectory.survey_file", "trajectory", "simulation",
        "simulation.integrator.dt", "simulation.duration", "fluid", "string", "string.mud_motor",
        "string.collar.length", "top_drive.control", "a..b", ".", "", "string.x.y.z",
        "rig.hook_mass", "bit_rock.model", "string.drill_pipe", "name", "zz_fuzz",
    ]),
    st.text(max_size=15),
)


@st.composite
def overrides(draw) -> list[str]:
    items = []
    for _ in range(draw(st.integers(1, 4))):
        path = draw(override_paths)
        value = draw(st.one_of(scalars.map(lambda v: yaml.safe_dump(v, default_flow_style=True)
                                           .removesuffix("\n...\n").strip()),
                               st.text(max_size=10), st.sampled_from(["", "[", "{a: 1}", "[1,2]"])))
        sep = draw(st.sampled_from(["=", "=", "==", ":", ""]))
        items.append(f"{path}{sep}{value}")
    return items


# --------------------------------------------------------------------------- the check
# problems of the document as a whole, and of a top-level key '' (whose dotted path is
# the empty string: the message names the key instead)
ROOT_MESSAGES = ("YAML syntax error", "the plan is empty", "the top level of a well plan",
                 "unknown key ''")


def check_plan(text: str, base_dir: Path, targets=(), set_=()) -> str:
    """Load, validate, run torque-and-drag and set up a run (model and solver) of one
    plan text; fail on any exception that is not a DrillsimError, or on a ConfigError
    without messages and paths."""
    try:
        document = yaml.safe_load(text)
    except Exception:  # noqa: BLE001 - the loader must report the syntax error itself
        document = None
    try:
        loaded = load_plan_text(text, base_dir=base_dir, source_name="fuzz.yaml",
                                overrides=list(set_))
    except ConfigError as exc:
        check_config_error(exc, text, isinstance(document, dict), targets)
        return "invalid (load)"
    assert not targets, f"a change that is never valid was accepted: {targets}\n{text}"
    try:
        result = api.validate(loaded)
    except DrillsimError as exc:
        assert str(exc).strip(), "an error without a message"
        assert exc.exit_code == 2, f"validate failed with exit code {exc.exit_code}: {exc}"
        return "invalid (validate)"
    assert isinstance(result, dict) and result["n_segments"] >= 1
    try:
        api.torque_and_drag(loaded)
    except DrillsimError as exc:
        assert str(exc).strip()
        return "valid, torque-drag refused"
    try:  # what `drillsim run` does before it compiles and writes anything
        simulation.make_solver(simulation.prepare(loaded))
    except DrillsimError as exc:
        assert str(exc).strip() and exc.exit_code == 2, f"{exc.exit_code}: {exc}"
        return "valid, run set-up refused"
    finite = all(math.isfinite(v) for v in result.values() if isinstance(v, float))
    return "valid" if finite else "valid, non-finite derived value"


def check_config_error(exc: ConfigError, text: str, mapping: bool, targets) -> None:
    assert exc.exit_code == 2
    assert exc.problems, "a ConfigError without problems"
    formatted = exc.format()
    assert formatted and "problem(s)" in formatted
    n_lines = text.count("\n") + 2
    for p in exc.problems:
        assert isinstance(p.message, str) and p.message.strip(), f"empty message: {p!r}"
        assert isinstance(p.path, str)
        if p.line is not None:
            assert 1 <= p.line <= n_lines, f"line {p.line} outside the file: {p}"
        if mapping and not p.path:
            # a problem of a mapping document is tied to a key, unless it is about the
            # document as a whole or names the --set override it came from
            assert p.message.startswith(ROOT_MESSAGES) or "--set" in p.message, (
                f"a problem without a path: {p}\n{text}")
    for dotted, why in targets:
        related = [p for p in exc.problems if p.path and (
            p.path == dotted or p.path.startswith(dotted + ".")
            or dotted.startswith(p.path + "."))]
        assert related, (f"{why} at {dotted}: no problem names it; got "
                         f"{[str(p) for p in exc.problems]}\n{text}")


def _count(kind: str, outcome: str) -> None:
    COUNTS[kind] += 1
    COUNTS[f"{kind}: {outcome}"] += 1
    event(outcome)


# --------------------------------------------------------------------------- the tests
@settings(max_examples=N_MUTATED, **SETTINGS)
@given(case=mutated_plans())
def test_mutated_plans(case, plan_folder):
    text, targets = case
    _count("mutated", check_plan(text, plan_folder, targets))


@settings(max_examples=N_TARGETED, **SETTINGS)
@given(case=targeted_plans())
def test_targeted_changes_are_named(case, plan_folder):
    text, targets = case
    _count("targeted", check_plan(text, plan_folder, targets))


@settings(max_examples=N_STRUCTURES, **SETTINGS)
@given(text=random_structures())
def test_random_structures(text, plan_folder):
    _count("structure", check_plan(text, plan_folder))


@settings(max_examples=N_TEXT, **SETTINGS)
@given(text=st.one_of(YAMLISH, st.text(max_size=80)))
def test_random_text(text, plan_folder):
    _count("text", check_plan(text, plan_folder))


@settings(max_examples=N_OVERRIDES, **SETTINGS)
@given(base=st.sampled_from(sorted(BASES)), set_=overrides())
def test_random_overrides(base, set_, plan_folder):
    text = yaml.safe_dump(BASES[base], sort_keys=False)
    _count("override", check_plan(text, plan_folder, set_=set_))


@settings(max_examples=N_CLI, **SETTINGS)
@given(case=mutated_plans())
def test_cli_validate(case, plan_folder):
    """`drillsim validate` on mutated plans: exit 0 or 2, never a traceback."""
    text, _ = case
    plan = plan_folder / "cli_fuzz.yaml"
    plan.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(plan)])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}\n{text}")
    assert result.exit_code in (0, 2), (
        f"exit {result.exit_code}\nstdout: {result.stdout}\nstderr: {result.stderr}\n{text}")
    assert "Traceback" not in result.output and "Traceback" not in result.stderr
    if result.exit_code == 2:
        assert result.stderr.startswith("drillsim: "), result.stderr
    COUNTS["cli"] += 1
    COUNTS[f"cli: exit {result.exit_code}"] += 1


def test_zz_enough_cases():
    """At least MIN_TOTAL generated plans went through the loader (when the whole
    module ran), and the strategies reach both outcomes."""
    ran = [k for k in ("mutated", "targeted", "structure", "text", "override") if COUNTS[k]]
    if len(ran) < 5:
        pytest.skip("only part of the module ran")
    total = sum(COUNTS[k] for k in ran)
    summary = ", ".join(f"{k}: {v}" for k, v in sorted(COUNTS.items()))
    print(f"\nfuzzed plans: {total} ({summary})")
    assert total >= MIN_TOTAL, summary
    assert COUNTS["mutated: valid"] > 50, summary  # mutations that keep a plan valid
    assert COUNTS["mutated: invalid (load)"] > 300, summary
    assert COUNTS["targeted: invalid (load)"] == COUNTS["targeted"], summary


# --------------------------------------------------------------------------- found cases
def _edit(base: str, old: str, new: str) -> str:
    text = (CONFIGS / f"{base}.yaml").read_text()
    assert old in text, f"test bug: {old!r} not in {base}"
    return text.replace(old, new, 1)


# each raised an unhandled exception (or was misread) before its fix; (text, a word the
# message must hold, where it fails: "load" or "validate")
FOUND = {
    "a control character": ("name: x\x07y\n", "character #x0007", "load"),
    "a component type that is a list": (
        _edit("vertical_well", "{type: collar,", "{type: [collar],"), "type", "load"),
    "an integer beyond float range": (
        _edit("vertical_well", "surface_rpm: 80", "surface_rpm: '10**400 rpm'"),
        "too large", "load"),
    "a decimal comma": (
        _edit("vertical_well", "fluid: {density: 1100}", "fluid: {density: '1,1 sg'}"),
        "decimal point", "load"),
    # on the unlumped mesh (on the default one it is lumped into the segment above)
    "a component too short to be a segment": (
        _edit("vertical_well", "length: 150,", "length: 3.8e-290,").replace(
            "simulation:\n", "simulation:\n  lump_short_components: false\n", 1),
        "string.1", "validate"),
    "a flow rate whose square overflows": (
        _edit("horizontal_well", 'flow_rate: "400 gpm"', "flow_rate: 1.3e154"),
        "operation.flow_rate", "validate"),
    "a build so slow that it is 1e18 m long": (
        _edit("horizontal_well", '"10 deg/30m"', '"1e-15 deg/30m"'), "section 1", "validate"),
    "a segment length of a micrometre": (
        _edit("horizontal_well", "segment_length: 30", "segment_length: 1e-6"),
        "segment_length", "validate"),
    "a linear mass so small that k/m overflows": (
        _edit("vertical_well", 'linear_mass: "21.9 lb/ft"', "linear_mass: 2.7e-299"),
        "natural frequency", "validate"),
    "a linear mass so small that LAPACK does not converge": (
        _edit("vertical_well", 'linear_mass: "21.9 lb/ft"', "linear_mass: 1.4e-158"),
        "natural frequency", "validate"),
}


@pytest.mark.parametrize("name", sorted(FOUND))
def test_found_cases(name, plan_folder):
    text, needle, stage = FOUND[name]
    if stage == "load":
        with pytest.raises(ConfigError) as info:
            load_plan_text(text, base_dir=plan_folder)
    else:
        loaded = load_plan_text(text, base_dir=plan_folder)
        with pytest.raises(DrillsimError) as info:
            api.validate(loaded)
        assert info.value.exit_code == 2
        with pytest.raises(DrillsimError):  # `drillsim run` refuses it the same way
            simulation.make_solver(simulation.prepare(loaded))
    assert needle in str(info.value), str(info.value)
    assert check_plan(text, plan_folder).startswith("invalid")
