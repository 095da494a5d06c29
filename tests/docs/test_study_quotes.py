"""The study numbers the README quotes are the committed tables' numbers.

The tables in docs/studies/ are written by scripts/run_studies.py, and
tests/studies/ re-run reduced cases against them (code -> table); this test closes the
chain (table -> prose): each quote below is recomputed from the committed table, with
the rounding the prose uses, and must appear in README.md as written.
"""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
STUDIES = ROOT / "docs" / "studies"


def rows(table: str, section: str | None = None) -> list[list[str]]:
    text = (STUDIES / table).read_text(encoding="utf-8")
    if section is not None:
        text = text.split(section, 1)[1].split("\n## ", 1)[0]
    return [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in text.splitlines()
            if line.startswith("| ") and not line.startswith("| ---")]


def cell(table: str, key: tuple[str, ...], column: int, section: str | None = None) -> str:
    for cells in rows(table, section):
        if tuple(cells[:len(key)]) == key:
            return cells[column]
    raise AssertionError(f"no row {key} in {table} {section or ''}")


def percent(ratio: str, decimals: int) -> str:
    return f"{100 * float(ratio):.{decimals}f} %"


AGITATOR = "agitator_sliding.md"
AT_246 = "## Agitator 246 m behind the bit"
STICK = "stick_slip_map.md"
OFF = "offbottom_stick_slip.md"


def quotes() -> list[tuple[str, str]]:
    """(quote as the README writes it, what the committed table gives)."""
    base = cell(AGITATOR, ("0 kN",), 4, AT_246)
    strong = cell(AGITATOR, ("40 kN", "5"), 4, AT_246)
    gain = cell(AGITATOR, ("40 kN", "5"), 5, AT_246)
    weak = cell(AGITATOR, ("246 m",), 2, "## Equal pulse power")
    strong_equal = cell(AGITATOR, ("246 m",), 1, "## Equal pulse power")
    times = {2: "twice", 3: "three times"}.get(round(float(strong_equal) / float(weak)), "?")
    mean_line = next(x for x in (STUDIES / STICK).read_text().splitlines()
                     if x.startswith("Mean severity over the map"))
    pi_mean = mean_line.split("pi ")[1].split(",")[0]
    soft_mean = mean_line.split("soft_torque ")[1].split(";")[0]
    stuck = [float(cell(OFF, ("threshold", rpm, "0.6"), 4)) for rpm in ("10", "15", "20")]
    return [
        (f"without the tool {percent(base, 1)}", f"ratio {base}"),
        (f"raises that to {percent(strong, 0)} ({float(gain[:-1]):.1f}x)", f"{strong}, {gain}"),
        (f"transfers {times} what 20 kN at 20 Hz does", f"{strong_equal} / {weak}"),
        (f"severity {float(cell(STICK, ('pi', '40', '120'), 3)):.1f} at 40 rpm and 120 kN", "pi row"),
        (f"({cell(STICK, ('pi', '120', '60'), 3)} at 120 rpm and 60 kN)", "pi row"),
        (f"from {pi_mean} to {soft_mean}", mean_line),
        (f"({100 * min(stuck):.0f}-{100 * max(stuck):.0f} % of the time at ratio\n"
         "  0.6, 10-20 rpm)", f"{stuck}"),
    ]


@pytest.mark.parametrize("quote, source", quotes())
def test_the_readme_quotes_the_committed_tables(quote, source):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert quote in readme, f"README.md should say {quote!r} (from {source})"
