//! Throughput of the multi-location kernel on beam recovery points (normal and shear stress,
//! abs-max principal, hysteresis gate): the workload of a frame FE model's location table.
//!
//! `cargo run --release -p haulsim-fatigue --example superpose_beam -- [M] [CH] [N] [RUNS]`
//!
//! M locations (default 3716, the built-in frame's recovery points) x CH load channels (6)
//! x N samples (72 000: 1 km at 2.78 m/s and 200 Hz). Loads: smooth, each channel a sum of
//! eight sinusoids between 0.5 and 15 Hz (ChaCha20 amplitudes and phases, 10 kN in all)
//! plus a static 20 kN; coefficients uniform in ±8 kPa/N (normal) and ±1.5 kPa/N (shear);
//! rainflow gate 0.1 MPa, residue as half cycles, the EN 1993-1-9 category-90 two-slope
//! curve; chunks of 4096 samples. Times the kernel on one thread, best of RUNS (default 3),
//! and prints one JSON line. No assertions: a benchmark, not a test.

use std::time::Instant;

use fatigue::multiaxial::Combination;
use fatigue::{MultiDamage, RainflowOptions, Superposition};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha20Rng;

#[path = "../benches/superpose_common.rs"]
mod common;

use common::{CHUNK, arg, thread_cpu_s};
const RATE_HZ: f64 = 200.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (m, ch, n, runs) = (arg(1, 3716), arg(2, 6), arg(3, 72_000), arg(4, 3).max(1));
    let mut rng = ChaCha20Rng::seed_from_u64(20_261_225);
    let loads: Vec<Vec<f64>> = (0..ch)
        .map(|_| {
            let waves: Vec<(f64, f64, f64)> = (0..8)
                .map(|_| {
                    (
                        0.5 + 14.5 * rng.random::<f64>(),
                        std::f64::consts::TAU * rng.random::<f64>(),
                        1.25e3 * rng.random::<f64>(),
                    )
                })
                .collect();
            (0..n)
                .map(|i| {
                    let t = i as f64 / RATE_HZ;
                    waves.iter().fold(2e4, |s, &(f, p, a)| {
                        s + a * (std::f64::consts::TAU * f * t + p).sin()
                    })
                })
                .collect()
        })
        .collect();
    let normal: Vec<f64> = (0..m * ch)
        .map(|_| 8e3 * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    let shear: Vec<f64> = (0..m * ch)
        .map(|_| 1.5e3 * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    let sup = Superposition::new(ch, normal, vec![0.0; ch])?
        .with_shear(shear, vec![Combination::AbsMaxPrincipal; m])?;
    let acc = common::category_90();
    let options = RainflowOptions {
        hysteresis: 1e5,
        ..RainflowOptions::default()
    };
    let mut best = f64::INFINITY;
    let mut best_cpu = f64::INFINITY;
    let mut out = Vec::new();
    for _ in 0..runs {
        let t = Instant::now();
        let c0 = thread_cpu_s();
        let mut md = MultiDamage::new(sup.clone(), vec![acc.clone()], options)?;
        for start in (0..n).step_by(CHUNK) {
            let end = (start + CHUNK).min(n);
            let cols: Vec<&[f64]> = loads.iter().map(|l| &l[start..end]).collect();
            md.push_chunk(&cols)?;
        }
        out = md.finish();
        best = best.min(t.elapsed().as_secs_f64());
        if let (Some(c0), Some(c1)) = (c0, thread_cpu_s()) {
            best_cpu = best_cpu.min(c1 - c0);
        }
    }
    let ls = (m * n) as f64;
    let cycles: f64 = out.iter().map(|l| l.damage.cycles).sum();
    let damage: f64 = out.iter().map(|l| l.damage.damage).sum();
    println!(
        "{{\"locations\": {m}, \"channels\": {ch}, \"samples\": {n}, \"runs\": {runs}, \
         \"serial_s\": {best:.6}, \"serial_cpu_s\": {best_cpu:.6}, \
         \"serial_cpu_loc_samples_per_s\": {:.4e}, \"ns_per_loc_sample\": {:.3}, \
         \"cycles_per_loc_sample\": {:.4}, \"damage_sum\": {damage:e}}}",
        ls / best_cpu,
        best_cpu / ls * 1e9,
        cycles / ls,
    );
    Ok(())
}
