// Shared by benches/superpose.rs, examples/superpose.rs and examples/superpose_beam.rs
// (included with #[path]); each uses some of it.
#![allow(dead_code)]

use fatigue::{BelowKnee, DamageAccumulator, MeanStressCorrection, SnCurve, StressMeasure};

/// Samples per chunk handed to the kernel (the pipeline's).
pub const CHUNK: usize = 4096;

/// The damage accumulator of the kernel benchmarks: the EN 1993-1-9 category-90 two-slope
/// curve (ΔS_C = 90 MPa at 2e6 cycles, slope 3, slope 5 below the knee at 5e6 cycles, no
/// cut-off) in stress ranges, no mean-stress correction.
pub fn category_90() -> DamageAccumulator {
    let sn = SnCurve::from_reference_point(
        StressMeasure::Range,
        90e6,
        2e6,
        3.0,
        5e6,
        BelowKnee::Slope(5.0),
    )
    .expect("a valid curve");
    DamageAccumulator::new(sn, MeanStressCorrection::None).expect("a valid accumulator")
}

/// Command-line argument `i` as a count (`1e6` and `1_000_000` accepted), or `default`.
pub fn arg(i: usize, default: usize) -> usize {
    std::env::args()
        .nth(i)
        .and_then(|s| s.replace('_', "").parse::<f64>().ok())
        .map_or(default, |v| v as usize)
}

/// CPU time of the calling thread [s] (Linux: `/proc/thread-self/schedstat`, nanoseconds
/// on the CPU), the figure that the load of a shared machine does not inflate.
pub fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}
