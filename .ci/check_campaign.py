"""Reads a campaign's summary with pandas (pyarrow for the Parquet), no project code: the
Parquet and the CSV hold the same table, every run completed, the charts are there.

Usage: python check_campaign.py OUT_DIR RUNS
"""
import pathlib
import sys

import numpy as np
import pandas as pd


def main(out: str, runs: int) -> None:
    d = pathlib.Path(out)
    csv = pd.read_csv(d / "summary.csv", keep_default_na=False, na_values=[""])
    pq = pd.read_parquet(d / "summary.parquet")
    assert list(csv.columns) == list(pq.columns), (list(csv.columns), list(pq.columns))
    assert len(pq) == runs, len(pq)
    assert (pq["run"].to_numpy() == np.arange(runs)).all()
    for col in pq.columns:
        a, b = csv[col], pq[col]
        if pd.api.types.is_numeric_dtype(b):
            assert np.allclose(a.to_numpy(float), b.to_numpy(float), rtol=0, atol=0, equal_nan=True), col
        else:
            assert (a.astype("string").fillna("") == b.astype("string").fillna("")).all(), col
    assert (pq["status"] == "completed").all(), pq[pq["status"] != "completed"][["run", "reason"]]
    charts = sorted(p.name for p in (d / "plots").iterdir())
    assert len(charts) >= 4 and all(c.endswith((".png", ".svg")) for c in charts), charts
    print(f"campaign {d.name}: {runs} runs, CSV = Parquet in {len(pq.columns)} columns, {len(charts)} chart files")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
