//! Throughput of the multi-location kernel ([`fatigue::MultiDamage`]) and the input of its
//! Python peer (`bench/superpose_peer.py`).
//!
//! `cargo run --release -p haulsim-fatigue --example superpose -- [M] [CH] [N] [RUNS] [DIR]`
//!
//! M locations (default 1000) x CH load channels (8) x N samples (200 000): random-walk loads
//! (cumulative sums of standard normals from ChaCha20, scaled to kN steps), coefficients
//! uniform in ±100 Pa/N, the EN 1993-1-9 category-90 two-slope curve (slope 3, 5 below the
//! knee at 5e6 cycles, no cut-off), no mean-stress correction, exact ASTM three-point
//! counting without gate, residue as half cycles; chunks of 4096 samples (the pipeline's).
//! Times the kernel best of RUNS (default 3) on one thread and on the rayon pool, prints one
//! JSON line, and with DIR writes `loads.f64` (CH x N, channel by channel), `coeffs.f64`
//! (M x CH, row-major), `damage.f64` (M), `meta.json` as raw little-endian f64 files.

use std::io::Write;
use std::time::Instant;

use fatigue::{DamageAccumulator, MultiDamage, RainflowOptions, Superposition};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha20Rng;

#[path = "../benches/superpose_common.rs"]
mod common;
#[path = "../benches/walk.rs"]
mod walk;

use common::{CHUNK, arg, thread_cpu_s};

fn write_f64(path: &std::path::Path, x: &[f64]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    for v in x {
        f.write_all(&v.to_le_bytes())?;
    }
    f.flush()
}

fn run(
    sup: &Superposition,
    acc: &DamageAccumulator,
    loads: &[Vec<f64>],
    parallel: bool,
) -> Vec<fatigue::LocationDamage> {
    let mut md = MultiDamage::new(sup.clone(), vec![acc.clone()], RainflowOptions::default())
        .expect("valid kernel");
    md.set_parallel(parallel);
    let n = loads[0].len();
    for start in (0..n).step_by(CHUNK) {
        let end = (start + CHUNK).min(n);
        let cols: Vec<&[f64]> = loads.iter().map(|l| &l[start..end]).collect();
        md.push_chunk(&cols).expect("finite loads");
    }
    md.finish()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (m, ch, n, runs) = (arg(1, 1000), arg(2, 8), arg(3, 200_000), arg(4, 3).max(1));
    let dir = std::env::args().nth(5).map(std::path::PathBuf::from);
    let loads: Vec<Vec<f64>> = (0..ch)
        .map(|j| {
            walk::random_walk(n, walk::SEED + j as u64)
                .into_iter()
                .map(|x| 1e3 * x)
                .collect()
        })
        .collect();
    let mut rng = ChaCha20Rng::seed_from_u64(walk::SEED ^ 0x5eed);
    let coeffs: Vec<f64> = (0..m * ch)
        .map(|_| 100.0 * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    let sup = Superposition::new(ch, coeffs.clone(), vec![0.0; ch])?;
    let acc = common::category_90();
    let mut best = [f64::INFINITY; 2];
    let mut best_cpu = f64::INFINITY;
    let mut out = Vec::new();
    for _ in 0..runs {
        for (p, b) in best.iter_mut().enumerate() {
            let t = Instant::now();
            let c0 = thread_cpu_s();
            let r = run(&sup, &acc, &loads, p == 1);
            *b = b.min(t.elapsed().as_secs_f64());
            if p == 0
                && let (Some(c0), Some(c1)) = (c0, thread_cpu_s())
            {
                best_cpu = best_cpu.min(c1 - c0);
            }
            if !out.is_empty() && r != out {
                return Err("results depend on the thread count".into());
            }
            out = r;
        }
    }
    let ls = (m * n) as f64;
    let cycles: f64 = out.iter().map(|l| l.damage.cycles).sum();
    let damage: f64 = out.iter().map(|l| l.damage.damage).sum();
    println!(
        "{{\"locations\": {m}, \"channels\": {ch}, \"samples\": {n}, \"runs\": {runs}, \
         \"threads\": {}, \"serial_s\": {:.6}, \"parallel_s\": {:.6}, \
         \"serial_loc_samples_per_s\": {:.4e}, \"parallel_loc_samples_per_s\": {:.4e}, \
         \"serial_cpu_s\": {:.6}, \"serial_cpu_loc_samples_per_s\": {:.4e}, \
         \"cycles_per_loc_sample\": {:.4}, \"damage_sum\": {:e}}}",
        rayon::current_num_threads(),
        best[0],
        best[1],
        ls / best[0],
        ls / best[1],
        best_cpu,
        ls / best_cpu,
        cycles / ls,
        damage
    );
    if let Some(d) = dir {
        std::fs::create_dir_all(&d)?;
        let flat: Vec<f64> = loads.iter().flatten().copied().collect();
        write_f64(&d.join("loads.f64"), &flat)?;
        write_f64(&d.join("coeffs.f64"), &coeffs)?;
        let dmg: Vec<f64> = out.iter().map(|l| l.damage.damage).collect();
        write_f64(&d.join("damage.f64"), &dmg)?;
        std::fs::write(
            d.join("meta.json"),
            format!(
                "{{\"locations\": {m}, \"channels\": {ch}, \"samples\": {n}, \
                 \"reference_range_Pa\": 90e6, \"reference_cycles\": 2e6, \"slope\": 3.0, \
                 \"knee_cycles\": 5e6, \"slope_below_knee\": 5.0, \"knee_range_Pa\": {:e}, \
                 \"serial_s\": {}, \"parallel_s\": {}}}\n",
                acc.curve().knee_stress,
                best[0],
                best[1]
            ),
        )?;
    }
    Ok(())
}
