//! Multi-location kernel throughput: 1000 locations x 8 random-walk load channels x 200 000
//! samples, superposed, counted (exact ASTM three-point, no gate, residue as half cycles) and
//! damaged (EN 1993-1-9 category 90 two-slope curve), in chunks of 4096 samples; on one thread
//! and on the rayon pool. Throughput in location-samples.
//!
//! `cargo bench -p haulsim-fatigue --bench superpose`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fatigue::{MultiDamage, RainflowOptions, Superposition};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::hint::black_box;

#[path = "superpose_common.rs"]
mod common;
#[path = "walk.rs"]
mod walk;

use common::CHUNK;

const M: usize = 1000;
const CH: usize = 8;
const N: usize = 200_000;

fn bench(c: &mut Criterion) {
    let loads: Vec<Vec<f64>> = (0..CH)
        .map(|j| {
            walk::random_walk(N, walk::SEED + j as u64)
                .into_iter()
                .map(|x| 1e3 * x)
                .collect()
        })
        .collect();
    let mut rng = ChaCha20Rng::seed_from_u64(walk::SEED ^ 0x5eed);
    let coeffs: Vec<f64> = (0..M * CH)
        .map(|_| 100.0 * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    let sup = Superposition::new(CH, coeffs, vec![0.0; CH]).unwrap();
    let acc = common::category_90();
    let mut g = c.benchmark_group("superpose_1000x8x200k");
    g.throughput(Throughput::Elements((M * N) as u64));
    g.sample_size(10);
    for parallel in [false, true] {
        let name = if parallel { "rayon" } else { "one_thread" };
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut md =
                    MultiDamage::new(sup.clone(), vec![acc.clone()], RainflowOptions::default())
                        .unwrap();
                md.set_parallel(parallel);
                for start in (0..N).step_by(CHUNK) {
                    let end = (start + CHUNK).min(N);
                    let cols: Vec<&[f64]> = loads.iter().map(|l| &l[start..end]).collect();
                    md.push_chunk(black_box(&cols)).unwrap();
                }
                black_box(md.finish())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
