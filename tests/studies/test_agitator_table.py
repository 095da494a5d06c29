"""The agitator study's committed numbers come from the code (issue 14: the table's
0.169 must be what `scripts/run_studies.py agitator_sliding` computes).

Runs two cases of configs/studies/agitator_sliding.yaml, the agitator 146 m behind the
bit without the tool and at 20 kN, 20 Hz (40 s each, about a second apiece), through
the same sweep and row code as the script, and checks that the committed rows of
docs/studies/agitator_sliding.md are reproduced as printed, digit for digit: a change of
the physics that moves a quoted number fails here until the study is re-run and its
table committed. The sweep's case files are keyed by the code too, so a re-run after a
change of drillsim cannot reuse the old code's results (tests/cli/test_sweep.py).
"""

from __future__ import annotations

import dataclasses
import importlib.util
from pathlib import Path

import pytest

from drillsim.sweep import load_study, run_study

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "configs" / "studies" / "agitator_sliding.yaml"
TABLE = ROOT / "docs" / "studies" / "agitator_sliding.md"
PIPE_BELOW = 120.0  # string.4.length of the first placement (146 m behind the bit)
CASES = ((0.0, 5.0), (20e3, 20.0))  # (amplitude N, frequency Hz): the base row first


def _load_script():
    spec = importlib.util.spec_from_file_location("run_studies",
                                                  ROOT / "scripts" / "run_studies.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


studies = _load_script()


@pytest.fixture(scope="module")
def rows(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("agitator")
    study = load_study(STUDY, output=out)
    fkey, akey, pkey = studies.AGITATOR_KEYS

    def key(overrides):
        return (studies._num(str(overrides[akey])), float(overrides[fkey]))

    keep = [i for i, case in enumerate(study.cases)
            if float(case.overrides[pkey]) == PIPE_BELOW and key(case.overrides) in CASES]
    assert len(keep) == len(CASES)
    reduced = dataclasses.replace(study, cases=[study.cases[i] for i in keep],
                                  case_origins=[study.case_origins[i] for i in keep])
    summary = Path(run_study(reduced, workers=1))
    return {(studies._num(r[akey]), float(r[fkey])): r for r in studies.read_rows(summary)}


def section_lines(place: float) -> list[str]:
    text = TABLE.read_text(encoding="utf-8")
    head = f"## Agitator {place:.0f} m behind the bit"
    assert head in text, head
    return text.split(head, 1)[1].split("\n## ", 1)[0].splitlines()


@pytest.mark.parametrize("case", CASES)
def test_committed_row_is_what_the_code_computes(rows, case):
    base = studies.value(rows[CASES[0]], "weight_transfer_ratio")
    row = rows[case]
    line = studies.agitator_line(case[0], case[1], row, base)
    committed = section_lines(studies.agitator_place(row))
    mine = line.split("|")[:3]
    theirs = next((x for x in committed if x.split("|")[:3] == mine), None)
    assert theirs is not None, f"no committed row {mine}"
    assert line == theirs, (
        f"docs/studies/agitator_sliding.md no longer matches the code:\n  committed {theirs}"
        f"\n  computed  {line}\nre-run: python scripts/run_studies.py agitator_sliding")


def test_the_quoted_equal_power_ratio(rows):
    """The 0.169 of '20 kN at 20 Hz' in the equal-pulse-power table."""
    wtr = studies.value(rows[(20e3, 20.0)], "weight_transfer_ratio")
    text = TABLE.read_text(encoding="utf-8")
    assert "| 146 m | " in text
    line = next(x for x in text.splitlines() if x.startswith("| 146 m | "))
    assert line.rstrip(" |").endswith(f"{wtr:.3f}")
