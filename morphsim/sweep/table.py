"""The sweep's results table: rows flattened to columns, written as CSV and Parquet, read back."""
from __future__ import annotations
import csv
import json
import math
import os
from typing import Any, Dict, List


# ----------------------------------------------------------------------------------------------
# the table
# ----------------------------------------------------------------------------------------------
def _cell(v):
    """A table cell: scalars as they are, anything else (lists, mappings) as JSON text."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return None if isinstance(v, float) and not math.isfinite(v) else v
    return json.dumps(v)


def flat_row(row: dict, keys: List[str], collect: List[str]) -> Dict[str, Any]:
    """A row as the table holds it: run, name, the parameters, the figures, then :data:`ROW_TAIL`."""
    out = {"run": row["run"], "name": row["name"]}
    out.update({k: _cell(row["params"].get(k)) for k in keys})
    figs = row.get("figures") or {}
    out.update({k: _cell(figs.get(k)) for k in collect})
    out.update({k: _cell(row.get(k)) for k in ROW_TAIL})
    return out


def _arrow_column(values: list):
    import pyarrow as pa

    vals = [v for v in values if v is not None]
    if vals and all(isinstance(v, bool) for v in vals):
        return pa.array(values, pa.bool_())
    if vals and all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return pa.array(values, pa.int64())
    if vals and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        return pa.array([None if v is None else float(v) for v in values], pa.float64())
    return pa.array([None if v is None else str(v) for v in values], pa.string())


def write_table(rows: List[dict], columns: List[str], out: str):
    """``OUT/results.csv`` and ``OUT/results.parquet`` (each written to a temporary file, then renamed)."""
    rows = sorted(rows, key=lambda r: r["run"])
    csv_path = os.path.join(out, "results.csv")
    with open(csv_path + ".tmp", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else repr(r[k]) if isinstance(r[k], float) else r[k])
                        for k in columns})
    os.replace(csv_path + ".tmp", csv_path)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:                           # pragma: no cover - pyarrow comes with rerun-sdk
        return
    table = pa.table({c: _arrow_column([r.get(c) for r in rows]) for c in columns})
    pq.write_table(table, os.path.join(out, "results.parquet.tmp"))
    os.replace(os.path.join(out, "results.parquet.tmp"), os.path.join(out, "results.parquet"))


def read_table(out: str) -> List[dict]:
    """The rows of ``OUT/results.parquet`` (typed), or of ``results.csv`` when pyarrow is missing."""
    try:
        import pyarrow.parquet as pq

        return pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    except ImportError:                           # pragma: no cover
        with open(os.path.join(out, "results.csv"), newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))


#: the columns after the parameters and the figures
ROW_TAIL = ("status", "exit_code", "error", "run_s", "attempts", "worker", "out_dir")
