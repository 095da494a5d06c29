"""`drillsim fit-agitator` (issue 8): reading bench data, fitting the agitator flow laws
f = c_f Q and F_a = c_F Q^2 (MODEL.md 7.1), their standard errors, the YAML snippet, the
figure, the example files of fielddata/ and the bad-input messages (exit 2)."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from drillsim.agitator_fit import BenchData, fit_agitator, read_bench
from drillsim.cli import app
from drillsim.cli.fit_agitator import COMMAND_NAME, register
from drillsim.config.schema import Agitator
from drillsim.errors import FieldDataError
from tests.cli_runner import invoke_cli

register(app)  # a no-op: drillsim.cli registers the command itself

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "fielddata" / "agitator_bench_test.csv"
TABLE = ROOT / "fielddata" / "agitator_force_table.csv"
GPM = 3.785411784e-3 / 60.0


def _load_script():
    spec = importlib.util.spec_from_file_location(
        "make_agitator_bench", ROOT / "scripts" / "make_agitator_bench.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


gen = _load_script()
C_F, C_FORCE, C_P = gen.C_F_TRUE, gen.C_FORCE_TRUE, gen.C_P_TRUE


def bench_data(rows: list[dict[str, float]]) -> BenchData:
    """Rows of gen.make_bench as BenchData in SI, without a file."""
    q = np.array([r["flow_rate_gpm"] for r in rows]) * GPM
    return BenchData(
        source="synthetic", flow_rate=q,
        frequency=np.array([r["frequency_Hz"] for r in rows]),
        force_amplitude=np.array([r["force_amplitude_kN"] for r in rows]) * 1e3,
        pressure_drop=np.array([r["pressure_drop_psi"] for r in rows]) * gen.PSI,
        columns={"flow_rate": "flow_rate_gpm", "frequency": "frequency_Hz",
                 "force_amplitude": "force_amplitude_kN", "pressure_drop": "pressure_drop_psi"},
        units={"flow_rate": "gpm", "frequency": "Hz", "force_amplitude": "kN",
               "pressure_drop": "psi"},
        lines=list(range(2, len(rows) + 2)))


def write_csv(path: Path, header: list[str], rows: list[list]) -> Path:
    path.write_text(",".join(header) + "\n"
                    + "".join(",".join(str(v) for v in row) + "\n" for row in rows))
    return path


def invoke(*args, code: int = 0):
    """Run `drillsim ARGS` in-process (tests/cli_runner.py)."""
    return invoke_cli(args, code)


# --------------------------------------------------------------------------- recovery
def test_bench_file_recovers_the_stated_laws_within_2_percent():
    fit = fit_agitator(read_bench(BENCH))
    assert fit.data.n_points == 12 and np.unique(fit.data.flow_rate).size == 12
    se = {"c_f": fit.frequency.standard_errors["frequency_per_flow"],
          "c_F": fit.force.standard_errors["force_per_flow_squared"],
          "c_p": fit.pressure.standard_errors["pressure_drop_per_flow_squared"]}
    est = {"c_f": fit.frequency_per_flow, "c_F": fit.force_per_flow_squared,
           "c_p": fit.pressure.parameters["pressure_drop_per_flow_squared"]}
    truth = {"c_f": C_F, "c_F": C_FORCE, "c_p": C_P}
    for key, true in truth.items():
        assert abs(est[key] / true - 1.0) < 0.02, (key, est[key])
        # the reported standard error covers the truth (95 % t interval, 11 dof)
        assert abs(est[key] - true) < stats.t.ppf(0.975, 11) * se[key], (key, est[key], se[key])
        # and is the size 3 % noise on 12 points implies (about 0.03 / sqrt(12) relative)
        assert 0.4 < se[key] / true / (0.03 / math.sqrt(12)) < 2.0, (key, se[key])
    # residuals: about 3 % rms, and they are what the fit leaves
    for lf, y in ((fit.frequency, fit.data.frequency), (fit.force, fit.data.force_amplitude)):
        assert 0.015 < lf.rms_relative_residual < 0.05
        np.testing.assert_allclose(lf.residuals, y - lf.fitted)
    assert fit.warnings == []


def test_standard_errors_are_calibrated_over_many_bench_tests():
    """400 synthetic tests (3 % noise, 12 flow rates): the estimates fall within 2 % of
    the truth and the 95 % intervals from the standard errors cover the truth about 95 %
    of the time; (estimate - truth) / s.e. has unit spread."""
    z = {"c_f": [], "c_F": [], "c_p": []}
    within = {"c_f": 0, "c_F": 0}
    n = 400
    for seed in range(n):
        fit = fit_agitator(bench_data(gen.make_bench(seed=1000 + seed)))
        for key, lf, name, truth in (
                ("c_f", fit.frequency, "frequency_per_flow", C_F),
                ("c_F", fit.force, "force_per_flow_squared", C_FORCE),
                ("c_p", fit.pressure, "pressure_drop_per_flow_squared", C_P)):
            value, se = lf.parameters[name], lf.standard_errors[name]
            z[key].append((value - truth) / se)
            if key in within:
                within[key] += abs(value / truth - 1.0) < 0.02
    t95 = stats.t.ppf(0.975, 11)
    for key, values in z.items():
        values = np.array(values)
        coverage = np.mean(np.abs(values) < t95)
        assert 0.91 < coverage < 0.99, (key, coverage)
        assert abs(np.mean(values)) < 0.15, (key, np.mean(values))
        assert 0.85 < np.std(values) < 1.25, (key, np.std(values))
    assert within["c_f"] / n > 0.95 and within["c_F"] / n > 0.9, within


def test_offset_fit_recovers_offset_and_slope():
    rng = np.random.default_rng(7)
    q = np.linspace(200, 600, 12) * GPM
    f = (2.0 + 450.0 * q) * (1 + 0.01 * rng.standard_normal(q.size))
    force = C_FORCE * q**2 * (1 + 0.03 * rng.standard_normal(q.size))
    data = BenchData("offset", q, f, force, None,
                     {"flow_rate": "flow_rate_m3_per_s", "frequency": "frequency_Hz",
                      "force_amplitude": "force_amplitude_N"},
                     {"flow_rate": "m3_per_s", "frequency": "Hz", "force_amplitude": "N"})
    plain = fit_agitator(data)
    assert any("try --offset" in w for w in plain.warnings)
    fit = fit_agitator(data, offset=True)
    p, se = fit.frequency_offset.parameters, fit.frequency_offset.standard_errors
    assert abs(p["frequency_offset"] - 2.0) < 3 * se["frequency_offset"]
    assert abs(p["frequency_per_flow"] - 450.0) < 3 * se["frequency_per_flow"]
    assert se["frequency_offset"] < 0.5
    assert any("offset" in w and "significant" in w for w in fit.warnings)
    snippet = yaml.safe_load(fit.yaml_snippet())
    assert snippet["frequency_per_flow"] == pytest.approx(fit.frequency_per_flow, rel=1e-5)


def test_absolute_error_model_recovers_constant_noise_data():
    rng = np.random.default_rng(3)
    q = np.linspace(200, 600, 12) * GPM
    f = C_F * q + 0.3 * rng.standard_normal(q.size)
    force = C_FORCE * q**2 + 800.0 * rng.standard_normal(q.size)
    data = BenchData("abs", q, f, force, None, {"flow_rate": "a", "frequency": "b",
                     "force_amplitude": "c"}, {"flow_rate": "gpm", "frequency": "Hz",
                     "force_amplitude": "kN"})
    fit = fit_agitator(data, noise="absolute")
    assert abs(fit.frequency_per_flow - C_F) < 3 * fit.frequency.standard_errors["frequency_per_flow"]
    assert abs(fit.force_per_flow_squared - C_FORCE) < 3 * fit.force.standard_errors["force_per_flow_squared"]
    with pytest.raises(FieldDataError, match="relative, absolute"):
        fit_agitator(data, noise="poisson")


def test_units_of_the_columns_do_not_change_the_fit(tmp_path):
    rows = gen.make_bench()
    base = fit_agitator(read_bench(BENCH))
    q_m3s = [r["flow_rate_gpm"] * GPM for r in rows]
    other = write_csv(
        tmp_path / "si.csv",
        ["Flow_Rate_L_per_min", "FREQUENCY_HZ", "force_amplitude_lbf", "pressure_drop_kPa", "note"],
        [[repr(q * 6e4), r["frequency_Hz"], repr(r["force_amplitude_kN"] * 1e3 / 4.4482216152605),
          repr(r["pressure_drop_psi"] * gen.PSI / 1e3), "x"] for q, r in zip(q_m3s, rows)])
    fit = fit_agitator(read_bench(other))
    assert fit.frequency_per_flow == pytest.approx(base.frequency_per_flow, rel=1e-9)
    assert fit.force_per_flow_squared == pytest.approx(base.force_per_flow_squared, rel=1e-9)
    assert (fit.pressure.parameters["pressure_drop_per_flow_squared"]
            == pytest.approx(base.pressure.parameters["pressure_drop_per_flow_squared"], rel=1e-9))
    m3s = write_csv(tmp_path / "m3s.csv", ["flow_rate_m3_per_s", "frequency_Hz", "force_amplitude_N"],
                    [[repr(q), r["frequency_Hz"], repr(r["force_amplitude_kN"] * 1e3)]
                     for q, r in zip(q_m3s, rows)])
    fit = fit_agitator(read_bench(m3s))
    assert fit.pressure is None
    assert fit.frequency_per_flow == pytest.approx(base.frequency_per_flow, rel=1e-9)


def test_comments_semicolons_bom_and_partial_pressure_column(tmp_path):
    path = tmp_path / "bench.csv"
    path.write_text("\ufeff# flow loop, 2024\nflow_rate_gpm;frequency_Hz;force_amplitude_kN;pressure_drop_psi\n"
                    "200;6.4;6.4;\n\n300;9.6;14.3;180\n400;12.8;25.5;320\n500;16.0;39.8;500\n",
                    encoding="utf-8")
    data = read_bench(path)
    assert data.lines == [3, 5, 6, 7]
    fit = fit_agitator(data)
    assert fit.pressure is not None and math.isnan(fit.pressure.fitted[0])
    assert fit.frequency_per_flow == pytest.approx(6.4 / (200 * GPM), rel=0.01)


# --------------------------------------------------------------------------- CLI
def test_cli_text_report_and_yaml_snippet_load_into_the_schema():
    result = invoke(COMMAND_NAME, BENCH)
    out = result.stdout
    assert "c_f = " in out and "c_F = " in out and "c_p = " in out and "+-" in out
    assert "residuals" in out and out.count("%") >= 36
    snippet = out.split("YAML for the agitator component:\n", 1)[1]
    keys = yaml.safe_load(snippet)
    assert set(keys) == {"frequency_per_flow", "force_per_flow_squared"}
    assert all(isinstance(v, float) for v in keys.values())
    component = Agitator(type="agitator", length=6, od=0.1715, id=0.0714, **keys)
    assert component.frequency_per_flow == pytest.approx(C_F, rel=0.02)
    assert component.force_per_flow_squared == pytest.approx(C_FORCE, rel=0.02)


def test_cli_json_and_plot(tmp_path):
    fig = tmp_path / "fit.png"
    result = invoke(COMMAND_NAME, BENCH, "--json", "--plot", fig, "--offset")
    data = json.loads(result.stdout)
    assert data["n_points"] == 12 and data["n_flow_rates"] == 12
    assert data["frequency_per_flow"] == pytest.approx(C_F, rel=0.02)
    assert data["force_per_flow_squared"] == pytest.approx(C_FORCE, rel=0.02)
    assert data["pressure_drop_per_flow_squared"] == pytest.approx(C_P, rel=0.03)
    assert data["frequency_per_flow_se"] > 0 and data["force_per_flow_squared_se"] > 0
    assert data["frequency_offset"] is not None and data["frequency_offset_se"] > 0
    for law in ("frequency", "frequency_with_offset", "force_amplitude", "pressure_drop"):
        assert len(data["fits"][law]["residuals"]) == 12
    assert data["fits"]["force_amplitude"]["parameters"]["force_per_flow_squared"]["unit"] == "N/(m3/s)^2"
    assert yaml.safe_load(data["yaml"])["force_per_flow_squared"] == pytest.approx(
        data["force_per_flow_squared"], rel=1e-5)
    assert data["plot"] == str(fig)
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and fig.stat().st_size > 20_000
    assert f"wrote {fig}" in result.stderr


def test_register_twice_adds_one_command():
    register(app)
    register(app)
    assert sum(c.name == COMMAND_NAME for c in app.registered_commands) == 1
    assert COMMAND_NAME in invoke("--help").stdout


# --------------------------------------------------------------------------- bad input
GOOD_HEADER = ["flow_rate_gpm", "frequency_Hz", "force_amplitude_kN"]
GOOD_ROWS = [[200, 6.4, 6.4], [300, 9.6, 14.3], [400, 12.8, 25.5], [500, 16.0, 39.8]]


@pytest.mark.parametrize("header, rows, needles", [
    pytest.param(["flow_rate_gpm", "freq_Hz", "force_amplitude_kN"], GOOD_ROWS,
                 ["missing a frequency column", "frequency_Hz", "rename 'freq_Hz'",
                  "found columns: 'flow_rate_gpm', 'freq_Hz', 'force_amplitude_kN'",
                  "expected: flow_rate_{gpm|L_per_min"], id="missing-column"),
    pytest.param(["Q", "f", "F"], GOOD_ROWS,
                 ["missing a flow_rate column", "missing a frequency column",
                  "missing a force_amplitude column", "found columns: 'Q', 'f', 'F'"],
                 id="no-known-column"),
    pytest.param(GOOD_HEADER, [[200, 6.4, 6.4], [200, 6.5, 6.3], [400, 12.8, 25.5]],
                 ["2 distinct flow rate(s)", "200, 400 gpm", "at least three distinct flow rates"],
                 id="two-flow-rates"),
    pytest.param(GOOD_HEADER, [[0, 0, 0]] + GOOD_ROWS + [[-50, 1, 1]],
                 ["non-positive flow rate", "line 2: flow_rate_gpm = 0",
                  "line 7: flow_rate_gpm = -50", "positive flow rate"], id="non-positive-flow"),
    pytest.param(["flow_rate_gpm", "frequency_Hz", "force_amplitude_kgf"], GOOD_ROWS,
                 ["unknown unit 'kgf' for force_amplitude", "force_amplitude_kN",
                  "force_amplitude_lbf"], id="unknown-force-unit"),
    pytest.param(["flow_rate_bbl_per_day", "frequency_Hz", "force_amplitude_kN",
                  "pressure_drop_atm"], [r + [1] for r in GOOD_ROWS],
                 ["unknown unit 'bbl_per_day' for flow_rate", "flow_rate_gpm",
                  "flow_rate_L_per_min", "flow_rate_m3_per_s",
                  "unknown unit 'atm' for pressure_drop", "pressure_drop_psi"],
                 id="unknown-flow-and-pressure-units"),
    pytest.param(["flow_rate", "frequency_Hz", "force_amplitude_kN"], GOOD_ROWS,
                 ["'flow_rate' has no unit suffix", "flow_rate_gpm"], id="no-unit-suffix"),
    pytest.param(["flow_rate_gpm", "flow_rate_L_per_min", "frequency_Hz", "force_amplitude_kN"],
                 [[r[0], r[0] * 3.785] + r[1:] for r in GOOD_ROWS],
                 ["2 columns give flow_rate", "keep one"], id="two-flow-columns"),
    pytest.param(GOOD_HEADER, GOOD_ROWS + [[600, "n/a", 57], [650, 20.5, ""]],
                 ["line 6: frequency_Hz = 'n/a' is not a number",
                  "line 7: force_amplitude_kN is empty"], id="bad-values"),
    pytest.param(GOOD_HEADER, GOOD_ROWS + [[600, 19.2, -57]],
                 ["negative", "line 6: force_amplitude_kN = -57"], id="negative-force"),
    pytest.param(GOOD_HEADER, [], ["followed by no data rows"], id="header-only"),
])
def test_bad_input_exits_2_with_a_message_that_says_what_to_fix(tmp_path, header, rows, needles):
    path = write_csv(tmp_path / "bench.csv", header, rows)
    with pytest.raises(FieldDataError) as info:
        read_bench(path)
    message = str(info.value)
    for needle in needles:
        assert needle in message, (needle, message)
    result = invoke(COMMAND_NAME, path, code=2)
    assert result.stdout == ""
    assert result.stderr.startswith("drillsim: ") and needles[0] in result.stderr


def test_bad_files_and_options_exit_2(tmp_path):
    assert "no such file" in invoke(COMMAND_NAME, tmp_path / "none.csv", code=2).stderr
    empty = tmp_path / "empty.csv"
    empty.write_text("\n# nothing\n")
    assert "the file is empty" in invoke(COMMAND_NAME, empty, code=2).stderr
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage")
    assert "not a UTF-8 text" in invoke(COMMAND_NAME, binary, code=2).stderr
    assert "is a directory" in invoke(COMMAND_NAME, tmp_path, code=2).stderr
    result = invoke(COMMAND_NAME, BENCH, "--plot", tmp_path / "no" / "fig.png", code=2)
    assert "does not exist" in result.stderr
    assert "relative, absolute" in invoke(COMMAND_NAME, BENCH, "--noise", "x", code=2).stderr


# --------------------------------------------------------------------------- fielddata
def test_fielddata_files_are_what_the_script_writes(tmp_path):
    gen.main(["--out-dir", str(tmp_path)])
    for name in (gen.BENCH_NAME, gen.TABLE_NAME):
        assert (tmp_path / name).read_text() == (ROOT / "fielddata" / name).read_text(), name
    assert (ROOT / "fielddata" / "agitator_README.md").is_file()


def test_force_table_is_whole_periods_of_the_stated_pulse():
    table = np.loadtxt(TABLE, delimiter=",", skiprows=1)
    with open(TABLE) as fh:
        assert fh.readline().strip() == "time_s,force_kN"
    t, force = table[:, 0], table[:, 1]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    period = 1.0 / gen.TABLE_FREQUENCY
    assert t[-1] == pytest.approx(gen.TABLE_PERIODS * period, abs=1e-9)
    assert force[-1] == force[0]  # closes on itself: repeat period t_last - t_first
    spectrum = np.abs(np.fft.rfft(force[:-1] - force[:-1].mean()))
    freqs = np.fft.rfftfreq(force.size - 1, d=t[1] - t[0])
    assert freqs[np.argmax(spectrum)] == pytest.approx(gen.TABLE_FREQUENCY, rel=1e-6)
    assert abs(force[:-1].mean()) < 0.5  # zero-mean oscillation, kN
    assert 0.5 * (force.max() - force.min()) == pytest.approx(gen.TABLE_AMPLITUDE, rel=0.05)
