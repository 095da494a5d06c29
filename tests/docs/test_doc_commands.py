"""README.md and docs/tutorial.md cannot drift: every command of their ```bash blocks
runs, as written, in a fresh folder holding copies of configs/, fielddata/ and scripts/
(the commands use paths relative to the repository and write their own files), in
document order, so that a later command finds the files an earlier one wrote.

How a block is read:
- lines are joined at a trailing backslash; `&&` separates commands; a line starting
  with `#` is a comment (in the tutorial, the expected message of a failing command);
  `  # ...` after a command is a comment;
- `drillsim ...` runs in this process (typer's CliRunner: fast, and the exit code and
  stderr are checked), `python scripts/...` in a subprocess of this interpreter;
- the environment set-up (`python3 -m venv`, `. .venv/bin/activate`, `pip install`) is
  not re-run: the tests run in that environment, and test_the_tests_run_in_the_set_up
  checks it (drillsim imported from this checkout, its console script beside this
  Python); `python -m pytest` is this suite and is not re-run either;
- a marker on the line before the fence changes what is expected:
  `<!-- docs-test: exit N -->` every command of the block exits with N (and the `#`
  lines under it, split at `...`, appear in its message), and
  `<!-- docs-test: skip: REASON -->` the block is not run (REASON says why and where
  it is covered instead). Any other command is an error of the docs, not skipped.
- an output block (a fence without a language) that starts with `wrote ` is the output
  of the last `drillsim run` above it (in the README, the set-up's run): it must match
  line for line, except the wall time and the real-time factor.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from typer.testing import CliRunner

from drillsim.cli import app

ROOT = Path(__file__).resolve().parents[2]
DOCS = ("README.md", "docs/tutorial.md")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.MULTILINE | re.DOTALL)
MARKER = re.compile(r"<!--\s*docs-test:\s*(exit\s+(\d+)|skip:\s*(.*?))\s*-->\s*$")
SET_UP = (("python3", "-m", "venv"), ("python", "-m", "venv"), (".",), ("source",),
          ("pip", "install"), ("python", "-m", "pip", "install"))
THIS_SUITE = (("python", "-m", "pytest"), ("pytest",))
WALL = re.compile(r"in [0-9.]+ s wall, [0-9.]+x real time")


@dataclass
class Block:
    doc: str
    line: int  # of the opening fence, 1-based
    commands: list[list[str]]
    comments: list[str]
    exit_code: int = 0
    skip: str | None = None
    output: list[str] = field(default_factory=list)  # the output block after it

    def __str__(self) -> str:
        return f"{self.doc}:{self.line}"


def split_commands(body: str) -> tuple[list[list[str]], list[str]]:
    joined = re.sub(r"\\\n\s*", " ", body)
    commands, comments = [], []
    for line in joined.splitlines():
        line = line.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line[1:].strip())
            continue
        words = shlex.split(line, comments=True)
        command: list[str] = []
        for word in words:
            if word == "&&":
                commands.append(command)
                command = []
            else:
                assert word not in ("|", ";", ">", "<"), f"shell syntax {word!r}: {line}"
                command.append(word)
        commands.append(command)
    return [c for c in commands if c], comments


def blocks_of(doc: str) -> list[Block]:
    text = (ROOT / doc).read_text(encoding="utf-8")
    blocks: list[Block] = []
    previous_end = 0
    for match in FENCE.finditer(text):
        language, body = match.group(1), match.group(2)
        line = text.count("\n", 0, match.start()) + 1
        if language == "" and blocks and body.startswith("wrote "):
            between = text[previous_end:match.start()]
            assert between.count("```") == 0, f"{doc}:{line}: output of which block?"
            blocks[-1].output = body.splitlines()
        previous_end = match.end()
        if language not in ("bash", "sh", "shell"):
            continue
        commands, comments = split_commands(body)
        block = Block(doc, line, commands, comments)
        before = text[:match.start()].rstrip("\n").splitlines()
        marker = MARKER.search(before[-1]) if before else None
        if marker and marker.group(2) is not None:
            block.exit_code = int(marker.group(2))
        elif marker:
            block.skip = marker.group(3)
        blocks.append(block)
    return blocks


def starts_with(command: list[str], prefixes) -> bool:
    return any(tuple(command[:len(p)]) == p for p in prefixes)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("docs")
    for name in ("configs", "fielddata", "scripts"):
        shutil.copytree(ROOT / name, folder / name)
    return folder


def run_command(command: list[str], cwd: Path) -> tuple[int, str, str]:
    if command[0] == "drillsim":
        result = CliRunner().invoke(app, command[1:])
        if result.exception is not None and not isinstance(result.exception, SystemExit):
            raise result.exception
        return result.exit_code, result.stdout, result.stderr
    if command[0] in ("python", "python3") and command[1].startswith("scripts/"):
        done = subprocess.run([sys.executable, *command[1:]], cwd=cwd, capture_output=True,
                              text=True, check=False)
        return done.returncode, done.stdout, done.stderr
    raise AssertionError(f"a command the docs test cannot run: {shlex.join(command)}; "
                         "mark its block <!-- docs-test: skip: REASON -->")


@pytest.mark.parametrize("doc", DOCS)
def test_every_command_block_runs(doc, workdir, monkeypatch):
    monkeypatch.chdir(workdir)
    blocks = blocks_of(doc)
    assert blocks, f"{doc} has no command blocks"
    ran = 0
    last_run = None
    for block in blocks:
        if block.skip is not None:
            assert block.skip, f"{block}: a skip marker needs its reason"
            continue
        for command in block.commands:
            if starts_with(command, SET_UP) or starts_with(command, THIS_SUITE):
                continue
            code, out, err = run_command(command, workdir)
            shown = shlex.join(command)
            assert "Traceback" not in err, f"{block}: {shown}\n{err}"
            assert code == block.exit_code, (
                f"{block}: {shown} exited {code}, the docs expect {block.exit_code}\n"
                f"stdout: {out[-2000:]}\nstderr: {err[-2000:]}")
            if block.exit_code:
                for comment in block.comments:
                    for piece in (p.strip() for p in comment.split("...")):
                        assert piece in err, f"{block}: {piece!r} not in the message {err}"
            if command[:2] == ["drillsim", "run"]:
                last_run = (err + out).splitlines()
            ran += 1
        if block.output:
            assert last_run is not None, f"{block}: output shown but no drillsim run"
            start = next(i for i, x in enumerate(last_run) if x.startswith("wrote "))
            got = last_run[start:start + len(block.output)]
            assert [WALL.sub("", x) for x in got] == [WALL.sub("", x) for x in block.output], (
                f"{block}: the output the docs show is not what the command prints:\n"
                + "\n".join(got))
    assert ran >= 3


def test_the_tutorial_marks_what_it_does_not_run():
    skipped = [b for b in blocks_of("docs/tutorial.md") if b.skip]
    assert skipped and all("tests/" in b.skip for b in skipped)
    failing = [b for b in blocks_of("docs/tutorial.md") if b.exit_code == 2]
    assert failing and failing[0].comments


def test_the_tests_run_in_the_set_up():
    """The README's set-up activates a virtual environment with drillsim installed from
    the clone; the suite must run in it (a drillsim from elsewhere, or a Python without
    the console script, would test something else)."""
    import drillsim

    assert Path(drillsim.__file__).resolve().is_relative_to(ROOT), drillsim.__file__
    script = Path(sys.executable).parent / "drillsim"
    assert script.is_file(), f"no drillsim console script beside {sys.executable}"
    readme = blocks_of("README.md")
    assert any(starts_with(c, SET_UP) for b in readme for c in b.commands)
    assert any(starts_with(c, THIS_SUITE) for b in readme for c in b.commands)
