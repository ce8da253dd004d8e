"""The reference data in tests/data is what its generator makes with the pinned versions:
tests/data/reference.stamp records the SHA-256 of the generator's inputs and of every data
file (tests/reference/stamp.py), so a changed generator, a changed pin or an edited data file
is caught here, not used silently."""

from __future__ import annotations

from tests.reference import stamp


def test_the_reference_data_is_current():
    assert stamp.problems() == [], "run: python -m tests.reference.make_core_reference (and commit tests/data)"


def test_the_stamp_notices_a_changed_input(monkeypatch, tmp_path):
    edited = tmp_path / "make_core_reference.py"
    edited.write_text((stamp.ROOT / stamp.INPUTS[0]).read_text() + "\n# changed\n")
    monkeypatch.setattr(stamp, "INPUTS", [str(edited)] + stamp.INPUTS[1:])
    assert any("changed since the data was made" in p or "is new" in p for p in stamp.problems())
