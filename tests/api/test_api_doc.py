"""docs/api.md cannot drift: its Python blocks run, in order and in one namespace, in a
fresh folder holding copies of configs/ and fielddata/ (the examples use paths relative
to the repository folder and write their own files)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "api.md"
BLOCK = re.compile(r"^```python\n(.*?)^```", re.MULTILINE | re.DOTALL)


def python_blocks(text: str) -> list[str]:
    return BLOCK.findall(text)


def test_the_doc_has_the_examples():
    blocks = python_blocks(DOC.read_text(encoding="utf-8"))
    code = "\n".join(blocks)
    assert len(blocks) >= 3
    for call in ("api.validate(", "api.torque_drag(", "api.run(", "api.summary(",
                 "api.tune_friction(", "api.fit_agitator(", "api.sweep("):
        assert call in code, f"docs/api.md has no example of {call}"


def test_the_doc_documents_every_function():
    from drillsim import api

    text = DOC.read_text(encoding="utf-8")
    for name in ("load", "validate", "torque_drag", "run", "summary", "plot",
                 "tune_friction", "fit_agitator", "sweep"):
        assert callable(getattr(api, name))
        assert f"### `{name}(" in text, f"docs/api.md does not document api.{name}"


def test_the_doc_examples_run(tmp_path, monkeypatch, capsys):
    for folder in ("configs", "fielddata"):
        shutil.copytree(ROOT / folder, tmp_path / folder)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "docs_api_example"}
    for number, block in enumerate(python_blocks(DOC.read_text(encoding="utf-8")), 1):
        exec(compile(block, f"docs/api.md python block {number}", "exec"), namespace)
    out = capsys.readouterr().out
    assert "horizontal" in out.lower() and "segments" in out
    assert "exit code 2" in out and "furlong" in out
    assert (tmp_path / "run.h5").is_file()
    assert "frequency_per_flow:" in out
    assert len(list((tmp_path / "two_flow_rates").glob("*.h5"))) == 2
