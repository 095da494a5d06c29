"""One in-process CLI runner for the tests: runs `drillsim ARGS`, checks the exit code
and that nothing escaped as an exception or printed a traceback."""

from typer.testing import CliRunner

from drillsim.cli import app


def invoke_cli(args, code: int = 0):
    args = [str(a) for a in args]
    result = CliRunner().invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{args}: {type(result.exception).__name__}: {result.exception}\n{result.stderr}")
    assert result.exit_code == code, (
        f"{args}: exit {result.exit_code}, expected {code}\nstdout: {result.stdout}\n"
        f"stderr: {result.stderr}")
    assert "Traceback" not in result.stderr
    return result
