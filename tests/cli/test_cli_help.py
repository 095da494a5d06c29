"""CLI conventions (issue 14 part 5): -h as well as --help on every command, typer's
shell completion, and help that reads at 80 columns."""

from __future__ import annotations

import pytest
import typer
from typer.testing import CliRunner

from drillsim.cli import app

COMMANDS = sorted(typer.main.get_command(app).commands)


def help_text(*args, columns=80):
    result = CliRunner().invoke(app, [*args], env={"COLUMNS": str(columns)})
    assert result.exit_code == 0, result.output
    return result.stdout


def test_init_is_a_command():
    assert "init" in COMMANDS


@pytest.mark.parametrize("command", ["", *COMMANDS])
def test_short_and_long_help_are_the_same(command):
    args = [command] if command else []
    assert help_text(*args, "-h") == help_text(*args, "--help")
    assert "Usage" in help_text(*args, "-h")


@pytest.mark.parametrize("command", ["", *COMMANDS])
def test_help_fits_80_columns(command):
    text = help_text(*([command] if command else []), "--help")
    assert max(len(line) for line in text.splitlines()) <= 80


def test_command_list_rows_are_whole_sentences_at_80_columns():
    """Each command's row is its first paragraph re-wrapped, not the docstring's own
    line breaks (which left ragged half-lines at 80 columns)."""
    command = typer.main.get_command(app)
    for name, sub in command.commands.items():
        assert sub.short_help and "\n" not in sub.short_help, name
    text = help_text("--help")
    rows = [line for line in text.splitlines() if line.startswith("│ ")]
    # a wrapped row fills its line up to the right border unless it ends a sentence
    assert all(len(row) == 80 for row in rows)


def test_shell_completion_is_offered(monkeypatch):
    text = help_text("--help")
    assert "--install-completion" in text and "--show-completion" in text
    # `--show-completion` detects the shell from the parent processes, which a test run
    # in the background or under CI may not have; typer's switch makes it take the shell
    # as its value instead (read when the command is built, at each invoke)
    monkeypatch.setenv("_TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION", "1")
    script = CliRunner().invoke(app, ["--show-completion", "bash"])
    assert script.exit_code == 0 and "drillsim" in script.stdout, (
        script.output, repr(script.exception))
