"""A finished case file is reused only by the code that wrote it (issue 14: a re-run of
scripts/run_studies.py after a change of drillsim reused the old code's case files and
wrote their numbers into the committed tables)."""

from __future__ import annotations

from pathlib import Path

from drillsim import api
from drillsim.sweep import naming

PLAN = Path(__file__).resolve().parents[2] / "configs" / "vertical_well.yaml"


def test_the_case_hash_covers_the_code(monkeypatch):
    loaded = api.load(PLAN)
    same = naming.config_hash(loaded)
    assert naming.config_hash(api.load(PLAN)) == same
    monkeypatch.setattr(naming, "code_digest", lambda: "another version of drillsim")
    assert naming.config_hash(loaded) != same


def test_the_code_digest_reads_the_package_sources():
    digest = naming.code_digest()
    assert len(digest) == 64 and digest == naming.code_digest()
