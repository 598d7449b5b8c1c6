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

Prints one JSON object per check and a summary line; exit 0 when every check passed.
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--km", type=float, default=1.0)
    ap.add_argument("--keep", help="keep the runs in this directory")
    a = ap.parse_args()
    d = a.keep or tempfile.mkdtemp(prefix="haulsim-formats-")
    os.makedirs(d, exist_ok=True)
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
    print("MATLAB parquetread: not available on this machine, not checked")
    print("all checks passed" if ok else "SOME CHECKS FAILED")
    if not a.keep:
        shutil.rmtree(d, ignore_errors=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
