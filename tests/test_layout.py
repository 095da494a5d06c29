"""Names once: the layout declaration (drillsim/layout/tables.py) is the one source of
every index, HDF5 channel and glossary row, and the kernels use names, not numbers."""

from __future__ import annotations

import re
from pathlib import Path

from drillsim import layout as L
from drillsim import output
from drillsim.kernels import enums
from drillsim.layout import glossary, tables

ROOT = Path(__file__).resolve().parents[1]
KERNELS = ROOT / "drillsim" / "kernels"


def test_the_glossary_section_is_the_declaration():
    text = glossary.GLOSSARY.read_text(encoding="utf-8")
    assert glossary.BEGIN in text and glossary.END in text
    assert glossary.with_section(text) == text, (
        "docs/glossary.md is out of date with drillsim/layout/tables.py: "
        "run `python -m drillsim.layout`")


def test_every_table_numbers_its_rows_in_order():
    seen = set()
    for table in tables.TABLES:
        for k, row in enumerate(table.rows):
            assert getattr(L, row.constant) == k, row.constant
            assert row.constant not in seen, f"{row.constant} declared twice"
            seen.add(row.constant)
            assert row.unit and row.description, row.constant
        assert getattr(L, table.count) == len(table.rows)
    assert L.n_state(3) == 12 + L.N_EXTRA
    assert L.EXTRA_NAMES == tuple(row.name for row in tables.EXTRA_STATES.rows)
    assert all(L.EXTRA_NAMES)


def test_the_writer_takes_every_channel_from_the_declaration():
    written = (output.SCALAR_CHANNELS + output.MOTOR_CHANNELS + output.AGITATOR_CHANNELS
               + output.NODE_CHANNELS + output.ENERGY_CHANNELS)
    names = [name for name, *_ in written] + [tables.BIT_DEPTH.dataset]
    assert len(names) == len(set(names))
    declared = {row.dataset: (row.unit, row.description)
                for table in (tables.OUTPUTS, tables.NODE_OUTPUTS, tables.ENERGY)
                for row in table.rows if row.dataset}
    declared[tables.MECHANICAL_ENERGY.dataset] = (tables.MECHANICAL_ENERGY.unit,
                                                  tables.MECHANICAL_ENERGY.description)
    assert {name for name, *_ in written} == set(declared)
    for name, _, unit, description in written:
        assert (unit, description) == declared[name]


def test_the_glossary_names_only_what_exists():
    """Every layout constant or mode code the hand-written glossary quotes is declared."""
    text = glossary.GLOSSARY.read_text(encoding="utf-8")
    quoted = set(re.findall(r"`([A-Z][A-Z0-9_]+)`", text))
    known = {name for name in dir(L) if name.isupper()} | {
        name for name in dir(enums) if name.isupper()}
    assert quoted - known == set()


def test_kernels_compare_modes_by_name_and_index_friction_states_by_name():
    mode = re.compile(r"\b(bit_model|control|coupling|mode|nf_avg|SP\[SP_\w+\])\s*[=!]=\s*-?\d")
    column = re.compile(r"\bfs\[\w+, *\d")
    for source in sorted(KERNELS.glob("*.py")):
        if source.name == "enums.py":
            continue
        for number, line in enumerate(source.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("#")[0]
            assert not mode.search(code), f"{source.name}:{number}: {line.strip()}"
            assert not column.search(code), f"{source.name}:{number}: {line.strip()}"


def test_the_plan_words_map_to_the_codes():
    assert enums.BIT_MODELS["detournay"] == enums.BIT_DETOURNAY
    assert set(enums.TD_CONTROLS) == {"none", "pi", "soft_torque"}
    assert set(enums.COUPLINGS.values()) == {enums.COUPLING_RESULTANT,
                                              enums.COUPLING_INDEPENDENT}
    for words in (enums.BIT_MODELS, enums.TD_MODELS, enums.TD_CONTROLS, enums.COUPLINGS,
                  enums.NF_TENSIONS):
        assert len(set(words.values())) == len(words)
