#!/usr/bin/env python3
"""bench/check_formats.py: the files `haulsim run` writes, read by other tools.

Usage (from the repository root, after `cargo build --release -p haulsim-cli`):

    /work/venv/bin/python bench/check_formats.py [--km 1.0] [--keep DIR]

1. Runs `haulsim run` three times on the same short scenario (default 1 km, seed 7):
   `--time-histories csv`, `--time-histories parquet --road-files parquet`,
   `--time-histories rpc3 --road-files rpc3`.
2. Parquet: reads loads.parquet, wheel_inputs.parquet and road.parquet with
   pandas.read_parquet, polars.read_parquet, pyarrow.parquet.read_table and DuckDB's
   read_parquet, all with no options (reference/parquet/check_read.py), and checks the
   column names and order, float64, every value bit-identical to the CSV file of the same
   run, and the footer metadata `haulsim.kind`.
3. RPC-III: reads loads.rsp and wheel_inputs.rsp with the independent `rpc-reader` package
   (reference/rpc3/rpc_reader_dump.py, which undoes rpc-reader's INT_FULL_SCALE/32768 factor)
   and checks every sample against the CSV value within the stated bound SCALE/2 (plus
   1e-9 SCALE for the decimal SCALE and the f64 arithmetic), channel names and units.

4. study.parquet: runs `haulsim study` on a tiny grid (7 cases x 2 seeds on a 120 m road)
   and reads study.parquet with pandas.read_parquet, polars.read_parquet,
   pyarrow.parquet.read_table and DuckDB's read_parquet, all with no options, and checks it
   against pandas.read_csv("study.csv"): the same column names and order, the same dtypes
   (except `seed`, unsigned in the Parquet file: uint64 against the CSV's int64), every
   value equal (floats bit-identical; `inf` and NaN included), and the footer metadata
   `haulsim.kind` = study with the scenario's `haulsim.scenario_toml`.

Prints one JSON object per check and a summary line; exit 0 when every check passed.
`--only study` runs check 4 alone.
MATLAB's parquetread is not available on this machine and is not checked.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HAULSIM = os.path.join(ROOT, "target", "release", "haulsim")
CHECK_READ = os.path.join(ROOT, "reference", "parquet", "check_read.py")
RPC_DUMP = os.path.join(ROOT, "reference", "rpc3", "rpc_reader_dump.py")


def haulsim(args, cwd):
    r = subprocess.run([HAULSIM] + args, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"haulsim {' '.join(args)} failed ({r.returncode}):\n{r.stderr[-2000:]}")


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f]
    return names, np.array(rows, dtype=np.float64).reshape(len(rows), len(names))


def check_rpc3(rsp, csv):
    names, want = read_csv(csv)
    r = subprocess.run([sys.executable, RPC_DUMP, rsp], capture_output=True, text=True)
    if r.returncode != 0:
        return {"file": rsp, "rpc-reader": f"failed: {r.stderr[-500:]}"}
    got = json.loads(r.stdout)
    chans = got["channels"]
    out = {"file": os.path.basename(rsp), "channels": len(chans), "points": got["points"]}
    problems = []
    worst = 0.0
    # the time column is not an RPC-III channel: DELTA_T
    dt = want[1, 0] - want[0, 0]
    if abs(got["delta_t"] - dt) > 1e-12 * dt:
        problems.append(f"DELTA_T {got['delta_t']} vs {dt}")
    cols = names[1:]
    if len(chans) != len(cols):
        problems.append(f"{len(chans)} channels, expected {len(cols)}")
    n = want.shape[0]
    for i, (c, ch) in enumerate(zip(cols, chans)):
        if ch["desc"] != c:
            problems.append(f"channel {i + 1} DESC {ch['desc']!r} vs {c!r}")
        v = np.asarray(got["rows"][i][:n])
        if v.shape[0] < n:
            problems.append(f"{c}: {v.shape[0]} points < {n}")
            continue
        scale = float(ch["scale"])
        err = np.max(np.abs(v - want[:, i + 1]))
        bound = scale / 2 * (1 + 1e-9) + 1e-300
        worst = max(worst, err / scale if scale > 0 else 0.0)
        if err > bound:
            problems.append(f"{c}: max error {err} > SCALE/2 = {scale / 2}")
    out["units"] = sorted({ch["units"] for ch in chans})
    out["worst_error_in_scale_steps"] = worst
    out["rpc-reader"] = "ok" if not problems else "; ".join(problems[:5])
    return out


STUDY_TOML = (
    "[road]\nlength = 120.0\nseed = 11\n\n[study]\nseeds = 2\n"
    'axes = { "road.bosses.height" = [0.04, 0.12], "road.bosses.ratio" = [0.06, 0.12, 0.24] }\n'
)


def same_values(a, b):
    """Series a and b equal value for value: floats bit for bit (NaN = NaN), else ==."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        a, b = a.astype(np.float64), b.astype(np.float64)
        return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64))
                    or np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a.astype(object), b.astype(object)))


def check_study(d):
    """study.parquet against pandas.read_csv('study.csv') with four readers."""
    import duckdb
    import pandas as pd
    import polars as pl
    import pyarrow.parquet as papq

    with open(os.path.join(d, "study.toml"), "w") as f:
        f.write(STUDY_TOML)
    haulsim(["study", "--config", "study.toml", "--out", "study"], d)
    pq = os.path.join(d, "study", "study.parquet")
    csv = os.path.join(d, "study", "study.csv")
    want = pd.read_csv(csv)
    res = {"file": "study.parquet", "bytes": os.path.getsize(pq),
           "csv_bytes": os.path.getsize(csv), "rows": len(want), "columns": len(want.columns)}
    readers = {
        "pandas": lambda: pd.read_parquet(pq),
        "polars": lambda: pl.read_parquet(pq).to_pandas(),
        "pyarrow": lambda: papq.read_table(pq).to_pandas(),
        "duckdb": lambda: duckdb.sql(f"SELECT * FROM read_parquet('{pq}')").df(),
    }
    ok = True
    for name, read in readers.items():
        try:
            got = read()
        except Exception as e:  # noqa: BLE001 - reported, not raised
            res[name] = f"failed: {e}"
            ok = False
            continue
        problems = []
        if list(got.columns) != list(want.columns):
            problems.append(f"columns {list(got.columns)} != {list(want.columns)}")
        else:
            for c in want.columns:
                if not same_values(got[c], want[c]):
                    problems.append(f"{c}: values differ")
        res[name] = "ok" if not problems else "; ".join(problems[:5])
        ok &= not problems
    # dtypes as pandas sees them, side by side (only seed may differ: uint64 vs int64)
    got = pd.read_parquet(pq)
    dt = {c: [str(want[c].dtype), str(got[c].dtype)] for c in want.columns if c in got}
    res["dtypes_csv_vs_parquet"] = {c: v[1] if v[0] == v[1] else f"{v[0]} vs {v[1]}"
                                    for c, v in dt.items()}
    differ = sorted(c for c, v in dt.items() if v[0] != v[1])
    if differ != ["seed"] or dt["seed"] != ["int64", "uint64"]:
        res["dtypes"] = f"unexpected dtype differences: {differ}"
        ok = False
    else:
        res["dtypes"] = "ok (seed: uint64 in the Parquet file, int64 from the CSV)"
    meta = {k.decode(): v.decode()
            for k, v in (papq.read_metadata(pq).metadata or {}).items()}
    with open(os.path.join(d, "study", "scenario.toml")) as f:
        toml = f.read()
    res["metadata"] = ("ok" if meta.get("haulsim.kind") == "study"
                       and meta.get("haulsim.scenario_toml") == toml
                       else f"haulsim.kind={meta.get('haulsim.kind')!r}, scenario_toml "
                            f"{'matches' if meta.get('haulsim.scenario_toml') == toml else 'differs'}")
    ok &= res["metadata"] == "ok"
    res["metadata_keys"] = sorted(meta)
    print(json.dumps(res))
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--km", type=float, default=1.0)
    ap.add_argument("--keep", help="keep the runs in this directory")
    ap.add_argument("--only", choices=["study"], help="run only this check")
    a = ap.parse_args()
    d = a.keep or tempfile.mkdtemp(prefix="haulsim-formats-")
    os.makedirs(d, exist_ok=True)
    if a.only == "study":
        ok = check_study(d)
        print("all checks passed" if ok else "SOME CHECKS FAILED")
        if not a.keep:
            shutil.rmtree(d, ignore_errors=True)
        sys.exit(0 if ok else 1)
    with open(os.path.join(d, "s.toml"), "w") as f:
        f.write(f"[road]\nlength = {a.km * 1000.0:.1f}\nseed = 7\n")
    haulsim(["run", "--config", "s.toml", "--out", "csv"], d)
    haulsim(["run", "--config", "s.toml", "--out", "pq", "--time-histories", "parquet",
             "--road-files", "parquet"], d)
    haulsim(["run", "--config", "s.toml", "--out", "rsp", "--time-histories", "rpc3",
             "--road-files", "rpc3"], d)
    ok = True
    for stem in ("loads", "wheel_inputs", "road"):
        pq = os.path.join(d, "pq", f"{stem}.parquet")
        csv = os.path.join(d, "csv", f"{stem}.csv")
        r = subprocess.run([sys.executable, CHECK_READ, pq, csv, f"haulsim.kind={stem}"],
                           capture_output=True, text=True)
        res = json.loads(r.stdout) if r.stdout.strip() else {"error": r.stderr[-500:]}
        res = {"file": f"{stem}.parquet", "bytes": os.path.getsize(pq),
               "csv_bytes": os.path.getsize(csv), **res}
        print(json.dumps(res))
        ok &= r.returncode == 0
    for stem in ("loads", "wheel_inputs"):
        res = check_rpc3(os.path.join(d, "rsp", f"{stem}.rsp"), os.path.join(d, "csv", f"{stem}.csv"))
        print(json.dumps(res))
        ok &= res.get("rpc-reader") == "ok"
    ok &= check_study(d)
    print("MATLAB parquetread: not available on this machine, not checked")
    print("all checks passed" if ok else "SOME CHECKS FAILED")
    if not a.keep:
        shutil.rmtree(d, ignore_errors=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
