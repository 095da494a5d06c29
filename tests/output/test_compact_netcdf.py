"""Issue 14 parts 1 and 2: run files that xarray and netCDF tools read in seconds and
metres, compact by default and lossless where it matters.

- every group opens with xarray (h5netcdf) with a `time` coordinate in seconds, /string
  with (time, md), and a DataTree opens the whole file;
- the issue's example: the mean WOB over seconds 30-60 is that of seconds 30-60;
- time series are chunked, gzip + shuffle; the along-string histories every
  simulation.output.string_interval (default 0.1 s) with their own time, the bit and
  surface channels at the full rate and identical whatever the string interval;
- simulation.output.precision: float32 on request, time and bit depth kept float64;
- bad string_interval values exit 2 with the field and the line;
- a run appended in many small chunks is no larger than one written in few.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

from drillsim.config.loader import load_plan
from drillsim.simulation import run as simulate
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
# drilling, so that WOB varies; 61 s holds the issue's window of seconds 30-60
DRILLING = ["operation.mode=drilling"]
LONG = 61.0
BUDGET_600_S = 25e6  # bytes: the issue's target for 600 s of the example


def _run(out: Path, duration: float, *overrides: str, **kwargs) -> Path:
    result = simulate(load_plan(HORIZONTAL, list(overrides)), out, overwrite=True,
                      duration=duration, **kwargs)
    assert result.complete
    return out


@pytest.fixture(scope="module")
def drilling(tmp_path_factory) -> Path:
    return _run(tmp_path_factory.mktemp("nc") / "drilling.h5", LONG, *DRILLING)


# --------------------------------------------------------------------------- xarray
def test_the_issue_example_averages_seconds_30_to_60(drilling):
    with h5py.File(drilling, "r") as f:
        t = f["time"][:]
        wob = f["bit/weight_on_bit"][:]
    window = (t >= 30.0) & (t <= 60.0)
    expected = wob[window].mean()
    assert window.sum() == 3001  # seconds, not samples 30-60
    with xr.open_dataset(drilling, engine="h5netcdf", group="bit") as ds:
        got = float(ds.weight_on_bit.sel(time=slice(30, 60)).mean())
        # a sample time is the double nearest k x 10 ms: exact lookups find it
        assert float(ds.weight_on_bit.sel(time=60.0)) == wob[6000]
    assert got == pytest.approx(expected, rel=1e-12)
    assert got != pytest.approx(wob[30:61].mean(), rel=1e-3)  # what samples would give


def test_datatree_selects_by_seconds_and_metres(drilling):
    with h5py.File(drilling, "r") as f:
        t_string = f["string/time"][:]
        md = f["string/md"][:]
        axial = f["string/axial_force"][:]
        hookload = f["surface/hookload"][:]
    tree = xr.open_datatree(drilling, engine="h5netcdf")
    try:
        string = tree["string"]
        assert string["axial_force"].dims == ("time", "md")
        picked = string["axial_force"].sel(time=slice(30, 60), md=slice(1400, 2000))
        rows = (t_string >= 30) & (t_string <= 60)
        cols = (md >= 1400) & (md <= 2000)
        np.testing.assert_array_equal(picked.values, axial[rows][:, cols])
        at = string["axial_force"].sel(time=45.0, md=2000.0, method="nearest")
        assert float(at["time"]) == pytest.approx(45.0)
        np.testing.assert_array_equal(tree["surface"]["hookload"].values, hookload)
        for group in ("bit", "surface", "energy", "motor", "agitator"):
            assert tree[group]["time"].attrs["units"] == "s", group
    finally:
        tree.close()


def test_cf_attributes(drilling):
    with h5py.File(drilling, "r") as f:
        assert f.attrs["Conventions"].startswith("CF-")
        missing = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not (obj.attrs.get("long_name")
                                                      and obj.attrs.get("units")):
                missing.append(name)

        f.visititems(visit)
        assert missing == []
    with xr.open_dataset(drilling, engine="h5netcdf", group="string") as ds:
        assert ds["md"].attrs["units"] == "m"
        assert ds["time"].attrs["units"] == "s"
        assert ds["time"].dtype == np.float64  # seconds, not decoded into dates


@pytest.mark.skipif(shutil.which("ncdump") is None, reason="ncdump (netcdf-bin) not installed")
def test_ncdump_reads_every_group(drilling):
    done = subprocess.run(["ncdump", "-h", str(drilling)], capture_output=True, text=True,
                          timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    header = done.stdout
    for group in ("bit", "surface", "energy", "string", "motor", "agitator"):
        assert f"group: {group} {{" in header, group
    assert "double weight_on_bit(time)" in header
    assert "float axial_force(time, md)" in header


# --------------------------------------------------------------------------- compact
def test_time_series_are_chunked_and_compressed(drilling):
    unfiltered = []

    def visit(name, obj):
        compressed = getattr(obj, "compression", None) == "gzip" and obj.shuffle
        # /state (drillsim.continuation) is one small sample rewritten in place at every
        # block, contiguous on purpose: a rewritten compressed chunk would move in the file
        if name.startswith("state/"):
            return
        if isinstance(obj, h5py.Dataset) and name != "string/md" and not (
                compressed and obj.chunks is not None):
            unfiltered.append(name)

    with h5py.File(drilling, "r") as f:
        f.visititems(visit)
    assert unfiltered == []


def test_size_budget_of_the_default_run(drilling):
    """Measured: 600 s of the example at the defaults writes 15 MB (rotating off bottom)
    and 17 MB (drilling), 182 MB before issue 14. A 61 s drilling run at the same rate
    must stay inside the 25 MB per 600 s budget."""
    per_second = drilling.stat().st_size / LONG
    assert per_second * 600.0 < BUDGET_600_S, f"{per_second * 600 / 1e6:.1f} MB per 600 s"


def test_string_interval_leaves_the_full_rate_channels_unchanged(tmp_path, drilling):
    """The along-string histories every 0.01 s (string_interval = interval) are the
    default file's at every tenth sample; every other dataset is identical."""
    full = _run(tmp_path / "full.h5", LONG, *DRILLING, "simulation.output.string_interval=0.01")
    with h5py.File(drilling, "r") as coarse, h5py.File(full, "r") as fine:
        assert fine["string/axial_force"].shape[0] == fine["time"].shape[0]
        assert coarse["string/axial_force"].shape[0] == math.ceil(LONG / 0.1) + 1
        for name in ("string/axial_force", "string/stuck", "string/time"):
            np.testing.assert_array_equal(coarse[name][()], fine[name][()][::10])
        names = []
        coarse.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for name in names:
            if not name.startswith("string/"):
                np.testing.assert_array_equal(coarse[name][()], fine[name][()], err_msg=name)


def test_float32_on_request(tmp_path):
    default = _run(tmp_path / "f64.h5", 2.0)
    small = _run(tmp_path / "f32.h5", 2.0, "simulation.output.precision=float32")
    with h5py.File(default, "r") as f64, h5py.File(small, "r") as f32:
        for name in ("time", "bit/time", "bit/depth", "string/md"):
            assert f32[name].dtype == np.float64, name
            np.testing.assert_array_equal(f32[name][()], f64[name][()])
        for name in ("bit/weight_on_bit", "surface/hookload", "motor/torque",
                     "agitator/force", "energy/friction_dissipation"):
            assert f64[name].dtype == np.float64 and f32[name].dtype == np.float32, name
            np.testing.assert_array_equal(f32[name][()], f64[name][()].astype(np.float32))
        np.testing.assert_array_equal(f32["string/torque"][()], f64["string/torque"][()])


def test_many_small_appends_leave_no_dead_space(tmp_path):
    """Samples are written in whole blocks, each compressed chunk once (drillsim.output),
    so 2 s appended sample by sample is about as large as the same run appended in one
    go, and identical in content."""
    few = _run(tmp_path / "few.h5", 2.0, chunk_wall_target=math.inf)
    many = _run(tmp_path / "many.h5", 2.0, chunk_wall_target=1e-9)
    assert many.stat().st_size < 1.3 * few.stat().st_size, (
        many.stat().st_size, few.stat().st_size)
    with h5py.File(few, "r") as a, h5py.File(many, "r") as b:
        for name in ("bit/weight_on_bit", "string/axial_force", "energy/mechanical_energy"):
            np.testing.assert_array_equal(a[name][()], b[name][()])


# --------------------------------------------------------------------------- input
def _plan_with_output(tmp_path: Path, output: str) -> tuple[Path, int]:
    text = HORIZONTAL.read_text(encoding="utf-8").replace(
        "  segment_length: 30\n", f"  segment_length: 30\n  output: {output}\n")
    plan = tmp_path / "plan.yaml"
    plan.write_text(text, encoding="utf-8")
    line = next(n for n, row in enumerate(text.splitlines(), 1) if "output:" in row)
    return plan, line


@pytest.mark.parametrize("output, message", [
    ("{interval: 0.02, string_interval: 0.01}", "finer than simulation.output.interval"),
    ("{interval: 0.02, string_interval: 0.05}", "not a whole multiple"),
    ("{string_interval: -0.1}", "must be > 0"),
    ("{string_interval: 3 parsecs}", "string_interval"),
    ("{precision: float16}", "float64, float32"),
])
def test_bad_output_settings_exit_2_with_field_and_line(tmp_path, output, message):
    plan, line = _plan_with_output(tmp_path, output)
    for command in ("validate", "run"):
        args = [command, plan] + (["-o", tmp_path / "r.h5", "--quiet"] if command == "run" else [])
        result = invoke_cli(args, code=2)
        assert "simulation.output." in result.stderr and message in result.stderr, result.stderr
        assert f"(line {line})" in result.stderr, result.stderr
    assert not (tmp_path / "r.h5").exists()


def test_unset_string_interval_follows_a_coarser_interval(tmp_path):
    """The default is 0.1 s, never finer than the output interval."""
    out = _run(tmp_path / "coarse.h5", 2.0, "simulation.output.interval=0.25")
    with h5py.File(out, "r") as f:
        np.testing.assert_array_equal(f["string/time"][()], f["time"][()])
