"""Issue 18.11 and 18.12: the defect table, run. Every row ends with a documented exit
code (0, 2, 3, 130), never 1 ("internal error"), and never prints a traceback
(tests/cli_runner.invoke_cli checks both), plus the smaller items of 18.12.
"""

from __future__ import annotations

import os
import sys

import pytest
from typer.testing import CliRunner

from drillsim.cli import app
from drillsim.cli.run import _factor_text
from tests.cli_runner import invoke_cli
from tests.hardening.conftest import CONFIGS, FIELDDATA, HORIZONTAL

TWIN = CONFIGS / "twin_well.yaml"
DRILL = FIELDDATA / "twin_drilling_log.csv"
PLAN = HORIZONTAL.read_text()


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "run.h5"
    invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.2", "-q"])
    return out


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- plans
def test_400_digit_integer(tmp_path):
    plan = _write(tmp_path, "big.yaml", PLAN.replace("surface_rpm: 60", "surface_rpm: " + "7" * 400))
    invoke_cli(["validate", plan], code=2)
    invoke_cli(["run", plan, "-o", tmp_path / "x.h5"], code=2)


def test_10000_deep_nesting(tmp_path):
    plan = _write(tmp_path, "deep.yaml", PLAN + "x: " + "{a: " * 10_000 + "1" + "}" * 10_000)
    invoke_cli(["validate", plan], code=2)
    invoke_cli(["torque-drag", plan], code=2)


# --------------------------------------------------------------------------- field data
def test_dev_zero_as_field_data():
    result = invoke_cli(["tune-friction", TWIN, "/dev/zero"], code=2)
    assert "not a regular file" in result.stderr


def test_sparse_file_as_field_data(tmp_path):
    sparse = tmp_path / "log.csv"
    with open(sparse, "wb") as handle:
        handle.truncate(1024 ** 3)
    result = invoke_cli(["tune-friction", TWIN, sparse], code=2)
    assert "MB" in result.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX FIFOs")
def test_fifo_as_field_data_does_not_hang(tmp_path):
    fifo = tmp_path / "log.csv"
    os.mkfifo(fifo)
    result = invoke_cli(["tune-friction", TWIN, fifo], code=2)
    assert "not a regular file" in result.stderr


def test_tune_friction_segment_length_too_fine():
    result = invoke_cli(["tune-friction", TWIN, DRILL, "--segment-length", "0.001"], code=2)
    assert "--segment-length" in result.stderr


# --------------------------------------------------------------------------- run files
def test_bit_flipped_run_file_given_to_summary_and_plot(tmp_path, run_file):
    """A byte flipped at many places of the file (superblock, object headers, the JSON
    attributes, data): summary and plot answer 0 (the flip hit data) or 2, never 1."""
    data = run_file.read_bytes()
    offsets = sorted(set(list(range(0, 4096, 61)) + list(range(4096, len(data), len(data) // 40))))
    codes = set()
    for n, offset in enumerate(offsets):
        damaged = bytearray(data)
        damaged[offset] ^= 0xFF
        path = tmp_path / "flipped.h5"
        path.write_bytes(bytes(damaged))
        commands = [["summary", path, "--json"]]
        if n % 8 == 0:  # the figure is slower: every eighth flip
            commands.append(["plot", path, "-o", tmp_path / "f.png", "--overwrite"])
        for args in commands:
            result = CliRunner().invoke(app, [str(a) for a in args])
            assert result.exit_code in (0, 2), (offset, result.exit_code, result.stderr)
            assert "Traceback" not in result.stderr and "internal error" not in result.stderr
            codes.add(result.exit_code)
    assert 2 in codes  # some flips were found out


def test_plot_bad_extension(tmp_path, run_file):
    result = invoke_cli(["plot", run_file, "-o", tmp_path / "fig.xyz"], code=2)
    assert "cannot write '.xyz'" in result.stderr


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                    reason="root writes into read-only folders")
def test_plot_to_a_read_only_folder(tmp_path, run_file):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        result = invoke_cli(["plot", run_file, "-o", folder / "fig.png"], code=2)
        assert "cannot write" in result.stderr
    finally:
        folder.chmod(0o755)


def test_plot_names_the_file_it_writes_and_does_not_overwrite(tmp_path, run_file):
    target = tmp_path / "figure"
    result = invoke_cli(["plot", run_file, "-o", target])
    assert (tmp_path / "figure.png").is_file() and not target.exists()
    assert f"wrote {target}.png" in result.stderr
    result = invoke_cli(["plot", run_file, "-o", target], code=2)
    assert "exists; use --overwrite" in result.stderr
    invoke_cli(["plot", run_file, "-o", target, "--overwrite"])


def test_plot_to_a_device_is_refused(tmp_path, run_file):
    fifo = tmp_path / "fig.png"
    os.mkfifo(fifo)
    result = invoke_cli(["plot", run_file, "-o", fifo, "--overwrite"], code=2)
    assert "not a regular file" in result.stderr


# --------------------------------------------------------------------------- 18.12
@pytest.mark.parametrize("address", ["garbage", "http://[::1", "tcp://127.0.0.1:99999",
                                     "ftp://host:8786"])
def test_a_malformed_scheduler_address_is_refused_at_once(tmp_path, address):
    study = _write(tmp_path, "study.yaml", f"base: {HORIZONTAL}\noutput: out\n"
                   "grid:\n  simulation.duration: [0.05]\n")
    result = invoke_cli(["sweep", study, "--scheduler", address], code=2)
    assert "is not a scheduler address" in result.stderr
    assert not list((tmp_path / "out").glob("*.h5"))  # no case ran


def test_mud_denser_than_steel_warns(tmp_path):
    result = invoke_cli(["validate", HORIZONTAL, "--set", "fluid.density=9.6 sg"])
    assert "warning: the mud (9600 kg/m3)" in result.stderr
    assert "warning: the static hookload is negative" in result.stderr
    quiet = invoke_cli(["validate", HORIZONTAL])
    assert "warning" not in quiet.stderr


def test_the_realtime_factor_is_never_0x():
    assert _factor_text(0.0031) == "0.0031x"
    assert _factor_text(0.4) == "0.4x"
    assert _factor_text(2.54) == "2.54x"
    assert _factor_text(143.4) == "143x"
