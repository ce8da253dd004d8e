"""The campaign's results as data: out/campaign/<name>/cells.parquet at full precision, and the
report printing each critical value to the search's resolution (not 3 significant digits)."""

from __future__ import annotations

import pyarrow.parquet as pq

from pumaftc import campaign
from pumaftc.campaign.report import at_resolution


def test_values_print_to_the_resolution():
    assert at_resolution(183.25, 0.25) == "183.25"
    assert at_resolution(183.0, 0.25) == "183.00"
    assert at_resolution(0.345, 0.005) == "0.345"
    assert at_resolution(104.0, 2.0) == "104"
    assert at_resolution(1.5, 0.5) == "1.5"


def test_cells_parquet_holds_every_cell_at_full_precision(built, tmp_path):
    f = tmp_path / "one.toml"
    f.write_text(
        """
[campaign]
name = "one"
check_fraction = 0.0
[fixed]
"controller.preset" = "tuned"
"plant.fault.kind" = "constant"
[axes]
"controller.mode" = ["pid"]
"plant.fault.joint" = [1, 4]
[search]
probe = 4
resolution = 0.25
"""
    )
    result = campaign.run(f, out=tmp_path / "out", workers=2, recordings=False)
    cells = pq.read_table(result.folder / "cells.parquet")
    assert cells.equals(result.cells)
    rows = cells.to_pylist()
    assert [r["status"] for r in rows] == ["boundary", "boundary"]
    report = result.report.read_text()
    for r in rows:
        # On the lattice 0, 0.25, …: a quarter N·m value, printed with its two decimals.
        assert (r["critical"] * 4) == round(r["critical"] * 4)
        assert f" {at_resolution(r['critical'], 0.25)} |" in report
