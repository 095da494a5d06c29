"""drillsim.api, the plain-Python face of every command (STYLE.md item 17): the same
results as the command line's --json, plain arguments in either form (SI numbers or
strings with units, LoadedPlan or path), DrillsimError for failures, nothing printed.

The CLI behaviour itself is tested in tests/cli, tests/tuning and tests/agitator; here
each function is compared with its command once, and its own arguments are checked."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from drillsim import api
from drillsim.config.loader import LoadedPlan, load_plan
from drillsim.errors import ConfigError, DrillsimError, FieldDataError, OutputError
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
TWIN_PLAN = ROOT / "configs" / "twin_well.yaml"
TWIN_BROOM = ROOT / "fielddata" / "twin_broomstick.csv"
BENCH = ROOT / "fielddata" / "agitator_bench_test.csv"
RPM80 = ["operation.surface_rpm=80"]


def _json(result) -> dict:
    return json.loads(result.stdout)


def _same(a, b) -> bool:
    """Equal as the JSON the CLI prints (NaN and inf are null there)."""
    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v

    return json.loads(json.dumps(clean(a))) == json.loads(json.dumps(clean(b)))


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("api") / "short.h5"
    return api.run(HORIZONTAL, out, RPM80, duration="1 s")


# --------------------------------------------------------------------------- plans
def test_load_a_path_with_overrides():
    loaded = api.load(str(HORIZONTAL), RPM80)
    assert isinstance(loaded, LoadedPlan)
    assert loaded.plan.operation.surface_rpm == 80
    assert loaded.overrides == RPM80


def test_load_returns_a_loaded_plan_as_it_is_or_reloads_it_with_more_overrides():
    loaded = api.load(HORIZONTAL)
    assert api.load(loaded) is loaded
    again = api.load(api.load(HORIZONTAL, RPM80), ["simulation.duration=3"])
    assert again.plan.operation.surface_rpm == 80
    assert again.plan.simulation.duration == 3
    assert again.overrides == [*RPM80, "simulation.duration=3"]


def test_a_bad_override_is_a_config_error_with_exit_code_2():
    with pytest.raises(ConfigError) as info:
        api.validate(HORIZONTAL, ["operation.surface_rpm=60 furlong"])
    assert info.value.exit_code == 2
    assert "operation.surface_rpm" in str(info.value)


# --------------------------------------------------------------------------- validate
def test_validate_is_the_cli_json(capsys):
    data = api.validate(HORIZONTAL, RPM80)
    assert capsys.readouterr() == ("", "")  # nothing printed
    assert _same(data, _json(invoke_cli(["validate", HORIZONTAL, "--set", RPM80[0], "--json"])))


def test_validate_takes_a_path_or_a_loaded_plan():
    assert api.validate(HORIZONTAL, RPM80) == api.validate(load_plan(HORIZONTAL, RPM80))


# --------------------------------------------------------------------------- torque-drag
def test_torque_drag_is_the_cli_json():
    data = api.torque_drag(HORIZONTAL, wob="60 kN", tob="3 kN*m")
    cli = _json(invoke_cli(["torque-drag", HORIZONTAL, "--wob", "60 kN", "--tob", "3 kN*m",
                            "--json"]))
    assert _same(data, cli)
    assert data["wob"] == 60e3 and data["tob"] == 3e3


def test_torque_drag_takes_numbers_in_si_and_the_former_name_still_works():
    by_text = api.torque_drag(HORIZONTAL, wob="60 kN")
    assert api.torque_drag(HORIZONTAL, wob=60e3) == by_text
    assert api.torque_and_drag(load_plan(HORIZONTAL), wob=60e3) == by_text


def test_torque_drag_names_a_bad_load():
    with pytest.raises(ConfigError, match="--wob/--tob") as info:
        api.torque_drag(HORIZONTAL, wob="60 kPa")
    assert "kPa" in str(info.value)


# --------------------------------------------------------------------------- run, summary
def test_run_report(short_run):
    result = short_run.result
    assert result.complete and result.path.is_file()
    assert result.simulated_time == pytest.approx(1.0)
    data = short_run.as_dict()
    assert data["output"] == str(result.path)
    assert data["n_nodes"] == result.n_nodes and data["dt"] == result.dt
    assert {k: data[k] for k in short_run.summary} == short_run.summary
    assert short_run.summary["to"] == pytest.approx(1.0)


def test_summary_is_the_cli_json(short_run):
    path = short_run.result.path
    data = api.summary(path, 0.25)
    assert data["from"] == 0.25
    assert _same(data, _json(invoke_cli(["summary", path, "--from", "0.25", "--json"])))
    assert api.summary(str(path)) == short_run.summary


def test_run_refuses_an_existing_file_without_overwrite(short_run):
    with pytest.raises(OutputError, match="exists"):
        api.run(HORIZONTAL, short_run.result.path, duration=0.1)


def test_run_calls_progress(tmp_path):
    seen = []
    api.run(HORIZONTAL, tmp_path / "p.h5", duration=0.5,
            progress=lambda t, total: seen.append((t, total)))
    assert seen and seen[-1][0] == pytest.approx(0.5)
    assert all(total == pytest.approx(0.5) for _, total in seen)


def test_summary_of_a_missing_file_is_exit_code_2(tmp_path):
    with pytest.raises(DrillsimError, match="not found") as info:
        api.summary(tmp_path / "none.h5")
    assert info.value.exit_code == 2


def test_plot_default_name(short_run, tmp_path):
    copy = tmp_path / "copy.h5"
    copy.write_bytes(short_run.result.path.read_bytes())
    assert api.plot(copy) == tmp_path / "copy.png"
    assert (tmp_path / "copy.png").stat().st_size > 10_000


# --------------------------------------------------------------------------- tune-friction
def test_tune_friction_is_the_cli_json():
    data = api.tune_friction(TWIN_PLAN, TWIN_BROOM, block_weight="300 kN")
    cli = _json(invoke_cli(["tune-friction", TWIN_PLAN, TWIN_BROOM, "--block-weight",
                            "300 kN", "--json"]))
    timing = {"wall_time_s", "timings_s"}
    assert _same({k: v for k, v in data.items() if k not in timing},
                 {k: v for k, v in cli.items() if k not in timing})
    assert data["plot"] is None and data["held"]["block_weight"] == 300e3


def test_tune_friction_takes_values_or_their_text():
    as_text = api.tune_friction(TWIN_PLAN, TWIN_BROOM, mu_cased="0.18", block_weight="300 kN",
                                depth_range="1500:2870", sigma=["pick_up_hookload=5 kN"])
    as_values = api.tune_friction(TWIN_PLAN, TWIN_BROOM, mu_cased=0.18, block_weight=300e3,
                                  depth_range=(1500, 2870),
                                  sigma={"pick_up_hookload": 5e3})
    for key in ("mu_open", "mu_open_stderr", "n_points", "held", "sigma", "rms_residual"):
        assert as_values[key] == as_text[key], key
    assert as_values["held"]["mu_cased"] == 0.18


@pytest.mark.parametrize("options, message", [
    ({"loss": "l1"}, "--loss 'l1': use 'huber' or 'linear'"),
    ({"mu_cased": "lots"}, "--mu-cased 'lots': expected 'fit', 'same'"),
    ({"mu_open": 3.0}, "--mu-open 3.0: a friction factor must be in [0, 2]"),
    ({"depth_range": "100"}, "--depth-range '100': expected LO:HI"),
    ({"depth_range": (900, 500)}, "LO must be smaller than HI"),
    ({"sigma": {"hookload_x": 1.0}}, "unknown channel 'hookload_x'"),
    ({"stale_run": -1}, "--stale-run must be >= 0"),
])
def test_tune_friction_bad_options(options, message):
    with pytest.raises(FieldDataError) as info:
        api.tune_friction(TWIN_PLAN, TWIN_BROOM, **options)
    assert message in str(info.value)
    assert info.value.exit_code == 2


def test_tune_friction_checks_the_figure_folder_first(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        api.tune_friction(tmp_path / "no_plan.yaml", TWIN_BROOM,
                          plot=tmp_path / "no" / "fig.png")


# --------------------------------------------------------------------------- fit-agitator
def test_fit_agitator_is_the_cli_json(tmp_path):
    fig = tmp_path / "fit.png"
    report = api.fit_agitator(BENCH, offset=True, plot=fig)
    assert report.plot == fig and fig.stat().st_size > 10_000
    assert report.fit.frequency_per_flow == pytest.approx(508, rel=0.02)
    cli = _json(invoke_cli(["fit-agitator", BENCH, "--offset", "--json"]))
    data = report.as_dict()
    assert data["plot"] == str(fig)
    assert _same({**data, "plot": None}, cli)


def test_fit_agitator_bad_noise_model():
    with pytest.raises(FieldDataError, match="--noise 'x': use one of relative, absolute"):
        api.fit_agitator(BENCH, noise="x")


# --------------------------------------------------------------------------- sweep
def test_sweep_report_and_progress(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(f"base: {HORIZONTAL}\ngrid:\n  simulation.duration: [0.3]\n"
                     "  operation.surface_rpm: [60, 80]\noutput: out\n", encoding="utf-8")
    calls = []
    outcome = api.sweep(study, workers=1, output=tmp_path / "cases",
                        progress=lambda done, total, row: calls.append((done, total, row)))
    assert calls[0] == (0, 2, None)
    assert [c[0] for c in calls[1:]] == [1, 2]
    assert not outcome.failed and not outcome.interrupted
    data = outcome.as_dict()
    assert data["n_cases"] == 2 and data["ran"] == 2 and data["failed"] == 0
    assert data["output"] == str(tmp_path / "cases")
    assert Path(data["summary"]).is_file()
    assert {c["status"] for c in data["cases"]} == {"ok"}
    again = api.sweep(study, workers=1, output=tmp_path / "cases")
    assert again.as_dict()["reused"] == 2


def test_sweep_workers_and_scheduler_exclude_each_other(tmp_path):
    with pytest.raises(ConfigError, match="--workers is for local runs"):
        api.sweep(tmp_path / "none.yaml", workers=2, scheduler="tcp://127.0.0.1:1")
