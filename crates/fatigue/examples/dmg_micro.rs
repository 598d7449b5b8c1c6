use fatigue::{
    BelowKnee, Cycle, CycleSink, DamageAccumulator, MeanStressCorrection, SnCurve, StressMeasure,
};
use std::time::Instant;
fn main() {
    let sn = SnCurve::from_reference_point(
        StressMeasure::Range,
        90e6,
        2e6,
        3.0,
        5e6,
        BelowKnee::Slope(5.0),
    )
    .unwrap();
    let acc = DamageAccumulator::new(sn, MeanStressCorrection::None).unwrap();
    let mut x: u64 = 0x9E3779B97F4A7C15;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 256;
    let reps = 20000;
    let cs: Vec<Cycle> = (0..n)
        .map(|i| {
            let r = 1e5 * 10f64.powf(3.0 * rnd());
            Cycle::between(i, 0.0, i + 1, r, if i % 7 == 0 { 0.5 } else { 1.0 }, false)
        })
        .collect();
    for _ in 0..3 {
        let mut a = acc.clone();
        let t = Instant::now();
        for _ in 0..reps {
            for c in &cs {
                a.cycle(c);
            }
        }
        let t1 = t.elapsed().as_secs_f64();
        let mut b = acc.clone();
        let t = Instant::now();
        for _ in 0..reps {
            b.cycles(&cs);
        }
        let t2 = t.elapsed().as_secs_f64();
        let m = (n * reps) as f64;
        println!(
            "cycle {:.2} ns  cycles {:.2} ns same={}",
            t1 / m * 1e9,
            t2 / m * 1e9,
            a.report() == b.report()
        );
    }
}
