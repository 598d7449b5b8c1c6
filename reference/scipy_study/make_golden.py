"""Golden data for the study statistics (crates/haulsim/src/study_stats.rs), from scipy/numpy.

Run: python3 reference/scipy_study/make_golden.py   (writes golden.json beside it)

- Student t quantiles and CDF: scipy.stats.t.ppf / t.cdf; incomplete beta: scipy.special.betainc.
- mean, sample std (ddof=1), median, 95 % t interval of the mean: numpy + scipy.stats.t.
- Pearson r: scipy.stats.pearsonr; least squares: scipy.stats.linregress.
- Percentile bootstrap of the correlation with the SplitMix64 index stream: the resampling
  is written out here independently (pure Python integers), the percentiles by numpy.percentile
  (method "linear").
"""
import json
import os

import numpy as np
import scipy
from scipy import special, stats

M64 = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15


def splitmix64(x):
    z = (x + GOLDEN) & M64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return z ^ (z >> 31)


def bootstrap(x, y, resamples, seed):
    """y[case][replicate]; the same replicate indices for every case in one resample."""
    n = min(len(v) for v in y)
    state = seed
    rs = []
    for _ in range(resamples):
        idx = []
        for _ in range(n):
            idx.append(splitmix64(state) % n)
            state = (state + GOLDEN) & M64
        means = [sum(v[i] for i in idx) / n for v in y]
        if np.std(means) == 0:
            continue
        rs.append(stats.pearsonr(x, means).statistic)
    means = [float(np.mean(v)) for v in y]
    return [float(stats.pearsonr(x, means).statistic), float(np.percentile(rs, 2.5)), float(np.percentile(rs, 97.5))]


rng = np.random.default_rng(20141101)
out = {"scipy": scipy.__version__, "numpy": np.__version__}
out["t"] = []
for df in [1, 2, 3, 4, 5, 7, 9, 14, 19, 29, 49, 99, 999]:
    for p in [0.6, 0.9, 0.975, 0.995]:
        out["t"].append({"df": df, "p": p, "ppf": float(stats.t.ppf(p, df))})
out["t_cdf"] = [{"df": df, "t": t, "cdf": float(stats.t.cdf(t, df))} for df in [1, 3, 9, 30] for t in [-3.0, -0.5, 0.0, 0.7, 2.0, 8.0]]
out["betainc"] = [{"a": a, "b": b, "x": x, "value": float(special.betainc(a, b, x))} for a in [0.5, 2.0, 15.0] for b in [0.5, 3.0] for x in [0.01, 0.3, 0.9]]
out["samples"] = []
for n in [2, 3, 5, 10, 17]:
    v = rng.normal(5.8, 0.3, n)
    m = float(np.mean(v))
    sd = float(np.std(v, ddof=1))
    half = float(stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n))
    out["samples"].append({"values": v.tolist(), "mean": m, "sd": sd, "median": float(np.median(v)),
                           "ci95": [m - half, m + half], "p2_5": float(np.percentile(v, 2.5)), "p97_5": float(np.percentile(v, 97.5))})
out["pearson"] = []
for k in range(4):
    x = [0.06, 0.12, 0.18, 0.24]
    y = (1e6 - 2e6 * np.array(x) + rng.normal(0, 4e4 * (k + 1), 4)).tolist()
    lr = stats.linregress(x, y)
    out["pearson"].append({"x": x, "y": y, "r": float(stats.pearsonr(x, y).statistic),
                           "slope": float(lr.slope), "intercept": float(lr.intercept), "r2": float(lr.rvalue ** 2)})
out["bootstrap"] = []
for k, (n, resamples, seed) in enumerate([(5, 500, 1), (10, 2000, 12345678901234567), (3, 300, 2**63 + 5)]):
    x = [0.06, 0.12, 0.18, 0.24]
    base = rng.normal(0, 0.1, n)
    y = [(6.0 - 1.5 * xi + base + rng.normal(0, 0.05, n)).tolist() for xi in x]
    out["bootstrap"].append({"x": x, "y": y, "resamples": resamples, "seed": seed, "result": bootstrap(x, y, resamples, seed)})

path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "golden.json")
with open(path, "w") as f:
    json.dump(out, f, indent=1)
print("wrote", path)
