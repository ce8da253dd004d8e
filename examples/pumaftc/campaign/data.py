"""The campaign's dataset: one Parquet row per run (every input, every metric, status, the FMU
builds, wall time), keyed by the SHA-256 of the run's inputs, in out/campaign/<name>/dataset/.

Results stream in as parts (`part-*.parquet`), each written to a temporary name and renamed
whole, so a campaign killed at any point (SIGKILL included) leaves only complete parts: run
again, it reads them and runs only the keys it lacks. No row is written twice; a key read
twice (which only a hand-copied part could cause) is taken once.
"""

from __future__ import annotations

import json
import os
import pathlib
import time

import pyarrow as pa
import pyarrow.parquet as pq

from . import verdict

METRIC_ARRAYS = ("max_e", "rms_e", "e_end", "peak_tau", "t_saturated")
METRIC_SCALARS = (
    "points",
    "t_end",
    "t_any_saturated",
    "divergence_time",
    "stop_time",
    "recovery_time",
    "worst_error",
    "fault_joint",
    "t_off",
)
# Columns a comparison of two datasets leaves out: when and how fast, not what (how a run used
# its shared prefix, and whether the fmpy check could start from it, depend on what the
# session had computed before: a resumed campaign computes again what a killed one had).
TIMING = ("wall_s", "created", "prefix", "prefix_difference")


def schema(param_columns: dict[str, str]) -> pa.Schema:
    """The columns: identity, the parameters (`param_columns`: name -> "float" | "string"),
    the run's result and metrics, the builds."""
    fields = [
        ("key", pa.string()),
        ("campaign", pa.string()),
        ("purpose", pa.string()),
        ("cell", pa.string()),
        ("backend", pa.string()),
        ("checks", pa.string()),
    ]
    fields += [(name, pa.float64() if kind == "float" else pa.string()) for name, kind in sorted(param_columns.items())]
    fields += [
        ("inputs", pa.string()),
        ("status", pa.string()),
        ("message", pa.string()),
        ("verdict", pa.string()),
        ("tolerated", pa.bool_()),
        ("recovered", pa.bool_()),
    ]
    fields += [(m, pa.float64()) for m in METRIC_SCALARS]
    fields += [(f"{m}_{j}", pa.float64()) for m in METRIC_ARRAYS for j in range(1, 7)]
    fields += verdict.FIELDS
    fields += [
        ("plant_guid", pa.string()),
        ("controller_guid", pa.string()),
        ("plant_sha256", pa.string()),
        ("controller_sha256", pa.string()),
        ("fmu_version", pa.string()),
        ("wall_s", pa.float64()),
        ("created", pa.float64()),
    ]
    return pa.schema(fields)


def flatten(result: dict) -> dict:
    """A runner result's metrics as columns (nulls where the run has none)."""
    m = result.get("metrics") or {}
    out = {
        "status": result.get("status"),
        "message": result.get("message", ""),
        "verdict": m.get("verdict"),
        "tolerated": m.get("tolerated"),
        "recovered": m.get("recovered"),
        "wall_s": result.get("wall_s"),
    }
    for k in METRIC_SCALARS:
        v = m.get(k)
        out[k] = None if v is None else float(v)
    for k in METRIC_ARRAYS:
        values = m.get(k) or [None] * 6
        for j, v in enumerate(values, 1):
            out[f"{k}_{j}"] = None if v is None else float(v)
    out.update(verdict.columns(result))
    return out


def unflatten(row: dict) -> dict:
    """The metrics of a stored row, in the runner's form."""
    m = {k: row.get(k) for k in METRIC_SCALARS}
    for k in METRIC_ARRAYS:
        m[k] = [row.get(f"{k}_{j}") for j in range(1, 7)]
    m.update(verdict=row.get("verdict"), tolerated=row.get("tolerated"), recovered=row.get("recovered"))
    return {
        "status": row.get("status"),
        "message": row.get("message"),
        "wall_s": row.get("wall_s"),
        "metrics": m if row.get("verdict") is not None else None,
        "stopped_at": row.get("stopped_at"),
        "stop_reason": row.get("stop_reason"),
    }


class Dataset:
    """The rows of one campaign's output folder."""

    def __init__(self, folder: pathlib.Path, schema: pa.Schema):
        self.folder = pathlib.Path(folder)
        self.schema = schema
        self.rows: dict[str, dict] = {}
        self._pending: list[dict] = []
        self._parts = 0
        self.folder.mkdir(parents=True, exist_ok=True)
        for stale in self.folder.glob(".part-*.tmp"):  # a write that was killed: never renamed
            stale.unlink()
        for part in sorted(self.folder.glob("part-*.parquet")):
            t = pq.read_table(part)
            for row in t.to_pylist():
                self.rows.setdefault(row["key"], row)
        self.loaded = len(self.rows)

    def __contains__(self, key: str) -> bool:
        return key in self.rows

    def get(self, key: str) -> dict | None:
        """The row of `key`, or None."""
        return self.rows.get(key)

    def add(self, row: dict) -> None:
        """A new row (ignored if its key is stored already); written at the next flush."""
        if row["key"] in self.rows:
            return
        row = {**row, "created": time.time()}
        self.rows[row["key"]] = row
        self._pending.append(row)

    def flush(self) -> None:
        """Writes the pending rows as one part, atomically."""
        if not self._pending:
            return
        self._parts += 1
        name = f"part-{time.time_ns():020d}-{os.getpid()}-{self._parts:05d}"
        tmp = self.folder / f".{name}.tmp"
        table = pa.Table.from_pylist(
            [{f.name: r.get(f.name) for f in self.schema} for r in self._pending], schema=self.schema
        )
        pq.write_table(table, tmp, compression="zstd")
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        tmp.replace(self.folder / f"{name}.parquet")
        self._pending.clear()

    def table(self) -> pa.Table:
        """Every row, sorted by key."""
        rows = sorted(self.rows.values(), key=lambda r: r["key"])
        return pa.Table.from_pylist([{f.name: r.get(f.name) for f in self.schema} for r in rows], schema=self.schema)


def read(folder: pathlib.Path) -> pa.Table:
    """A dataset folder as one table (for analysis: `campaign_data.read(path).to_pandas()`)."""
    parts = sorted(pathlib.Path(folder).glob("part-*.parquet"))
    if not parts:
        raise FileNotFoundError(f"{folder} holds no part-*.parquet")
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="default")
    seen, keep = set(), []
    for i, k in enumerate(table.column("key").to_pylist()):
        if k not in seen:
            seen.add(k)
            keep.append(i)
    return table.take(keep)


def inputs_json(run) -> str:
    """A run's inputs as the JSON text of the dataset's `inputs` column."""
    return json.dumps(run.inputs(), sort_keys=True)
