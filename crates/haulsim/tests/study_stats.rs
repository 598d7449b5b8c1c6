//! The study statistics against scipy/numpy (reference/scipy_study/, make_golden.py).

use haulsim::study_stats::*;
use serde_json::Value;

fn golden() -> Value {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../reference/scipy_study/golden.json"
    );
    serde_json::from_str(&std::fs::read_to_string(p).expect("golden.json")).expect("json")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(f).collect()
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * b.abs().max(1e-300),
        "{what}: {a} vs scipy {b} (rel tol {rel})"
    );
}

/// Tolerances: the t quantile and CDF to 1e-10 relative (bisection to machine precision on a
/// continued fraction good to ~1e-15; scipy's own Boost implementation is good to ~1e-15);
/// sums and moments to 1e-12 (a few ulps of rounding order); bootstrap intervals to 1e-12
/// (the same resamples, only the summation order of numpy differs).
#[test]
fn val_study_statistics_match_scipy() {
    let g = golden();
    for t in g["t"].as_array().unwrap() {
        let (df, p) = (f(&t["df"]), f(&t["p"]));
        close(
            t_quantile(p, df),
            f(&t["ppf"]),
            1e-10,
            &format!("t.ppf({p}, {df})"),
        );
    }
    for t in g["t_cdf"].as_array().unwrap() {
        close(t_cdf(f(&t["t"]), f(&t["df"])), f(&t["cdf"]), 1e-10, "t.cdf");
    }
    for b in g["betainc"].as_array().unwrap() {
        close(
            inc_beta(f(&b["a"]), f(&b["b"]), f(&b["x"])),
            f(&b["value"]),
            1e-10,
            "betainc",
        );
    }
    for s in g["samples"].as_array().unwrap() {
        let v = floats(&s["values"]);
        close(mean(&v), f(&s["mean"]), 1e-12, "mean");
        close(std_dev(&v), f(&s["sd"]), 1e-12, "sd");
        close(median(&v), f(&s["median"]), 1e-12, "median");
        close(percentile(&v, 2.5), f(&s["p2_5"]), 1e-12, "p2.5");
        close(percentile(&v, 97.5), f(&s["p97_5"]), 1e-12, "p97.5");
        let (_, lo, hi) = mean_ci95(&v);
        let ci = floats(&s["ci95"]);
        close(lo, ci[0], 1e-10, "ci low");
        close(hi, ci[1], 1e-10, "ci high");
    }
    for p in g["pearson"].as_array().unwrap() {
        let (x, y) = (floats(&p["x"]), floats(&p["y"]));
        close(pearson(&x, &y), f(&p["r"]), 1e-12, "pearson");
        let fit = line_fit(&x, &y);
        close(fit.slope, f(&p["slope"]), 1e-10, "slope");
        close(fit.intercept, f(&p["intercept"]), 1e-10, "intercept");
        close(fit.r2, f(&p["r2"]), 1e-10, "r2");
    }
    for b in g["bootstrap"].as_array().unwrap() {
        let x = floats(&b["x"]);
        let y: Vec<Vec<f64>> = b["y"].as_array().unwrap().iter().map(floats).collect();
        let seed = b["seed"].as_u64().unwrap();
        let n = b["resamples"].as_u64().unwrap() as usize;
        let (r, lo, hi) = pearson_bootstrap(&x, &y, n, seed);
        let want = floats(&b["result"]);
        close(r, want[0], 1e-12, "bootstrap r");
        close(lo, want[1], 1e-12, "bootstrap low");
        close(hi, want[2], 1e-12, "bootstrap high");
    }
}
