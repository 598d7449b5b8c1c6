//! Property tests: streaming versus whole, fast versus the slow reference, three-point
//! versus four-point, invariants of counting and damage.

use std::collections::BTreeMap;

use fatigue::{
    BelowKnee, Cycle, DamageAccumulator, MeanStressCorrection, Method, PseudoDamage, Rainflow,
    RainflowError, RainflowOptions, ResidueRule, SnCurve, StressMeasure, Summary, count_into,
    pseudo_damage, reference,
};
use proptest::prelude::*;

const METHODS: [Method; 2] = [Method::ThreePoint, Method::FourPoint];
const RULES: [ResidueRule; 3] = [
    ResidueRule::HalfCycles,
    ResidueRule::Repeated,
    ResidueRule::Discard,
];

fn cumsum(v: Vec<f64>) -> Vec<f64> {
    let mut s = 0.0;
    v.into_iter()
        .map(|d| {
            s += d;
            s
        })
        .collect()
}

/// Signals of four kinds: continuous iid, small integers (plateaus, many exact ties),
/// integer random walk (plateaus, ties), continuous random walk.
fn signal() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(-100.0..100.0f64, 0..300),
        prop::collection::vec(-3i32..=3, 0..300)
            .prop_map(|v| v.into_iter().map(f64::from).collect()),
        prop::collection::vec(-2i32..=2, 0..300)
            .prop_map(|v| cumsum(v.into_iter().map(f64::from).collect())),
        prop::collection::vec(-1.0..1.0f64, 0..300).prop_map(cumsum),
    ]
}

/// Continuous signals (exact ties have probability ~0).
fn continuous_signal() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(-100.0..100.0f64, 0..300),
        prop::collection::vec(-1.0..1.0f64, 0..300).prop_map(cumsum),
    ]
}

fn options() -> impl Strategy<Value = RainflowOptions> {
    (0usize..2, 0usize..3, prop_oneof![Just(0.0), 0.0..2.0f64]).prop_map(|(m, r, h)| {
        RainflowOptions {
            method: METHODS[m],
            residue: RULES[r],
            hysteresis: h,
        }
    })
}

fn count(x: &[f64], opts: RainflowOptions) -> (Vec<Cycle>, Summary) {
    let mut v = Vec::new();
    let s = count_into(x, opts, &mut v).unwrap();
    (v, s)
}

fn count_chunked(x: &[f64], opts: RainflowOptions, sizes: &[usize]) -> (Vec<Cycle>, Summary) {
    let mut rf = Rainflow::with_options(opts).unwrap();
    let mut v = Vec::new();
    let mut rest = x;
    let mut k = 0;
    while !rest.is_empty() {
        let n = sizes
            .get(k % sizes.len().max(1))
            .copied()
            .unwrap_or(1)
            .min(rest.len());
        let (a, b) = rest.split_at(n);
        rf.push(a, &mut v).unwrap();
        rf.push(&[], &mut v).unwrap(); // empty chunks are harmless
        rest = b;
        k += 1;
    }
    let s = rf.finish(&mut v);
    (v, s)
}

/// Σ count per exact (range, mean).
fn spectrum<'a, I: IntoIterator<Item = &'a Cycle>>(cycles: I) -> BTreeMap<(u64, u64), f64> {
    let mut m = BTreeMap::new();
    for c in cycles {
        *m.entry((c.range.to_bits(), c.mean.to_bits()))
            .or_insert(0.0) += c.count;
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn chunked_equals_whole(x in signal(), opts in options(), sizes in prop::collection::vec(1usize..40, 1..8)) {
        let whole = count(&x, opts);
        let chunked = count_chunked(&x, opts, &sizes);
        prop_assert_eq!(&whole.0, &chunked.0);
        prop_assert_eq!(whole.1, chunked.1);
    }

    #[test]
    fn fast_equals_reference(x in signal(), opts in options()) {
        let (fast, _) = count(&x, opts);
        let slow = reference::rainflow(&x, opts);
        if opts.residue == ResidueRule::Repeated {
            // First pass identical (values, indices, order); the closed residue identical as
            // a range–mean spectrum (the reference closes it by ASTM §5.4.5 rotation, the fast
            // code by counting the residue twice).
            let first = |v: &[Cycle]| v.iter().filter(|c| !c.residue).copied().collect::<Vec<_>>();
            prop_assert_eq!(first(&fast), first(&slow));
            prop_assert_eq!(spectrum(fast.iter().filter(|c| c.residue)), spectrum(slow.iter().filter(|c| c.residue)));
        } else {
            prop_assert_eq!(fast, slow);
        }
    }

    #[test]
    fn turning_points_equal_reference(x in signal(), h in prop_oneof![Just(0.0), 0.0..2.0f64]) {
        let fast = fatigue::reversals(&x, h).unwrap();
        let slow = if h > 0.0 { reference::reversals_with_hysteresis(&x, h) } else { reference::reversals(&x) };
        prop_assert_eq!(&fast, &slow);
        // Every range between consecutive gated reversals except the last exceeds the gate.
        if fast.len() >= 3 {
            for w in fast[..fast.len() - 1].windows(2) {
                prop_assert!((w[1].value - w[0].value).abs() > h);
            }
        }
    }

    #[test]
    fn half_cycle_count_matches_reversals(x in signal(), m in 0usize..2, h in prop_oneof![Just(0.0), 0.0..2.0f64]) {
        // Every range between consecutive reversals is counted once as half of a cycle:
        // 2 Σ count = reversals − 1.
        let opts = RainflowOptions { method: METHODS[m], residue: ResidueRule::HalfCycles, hysteresis: h };
        let (cycles, s) = count(&x, opts);
        if s.reversals > 0 {
            prop_assert_eq!(2.0 * s.count, (s.reversals - 1) as f64);
        }
        let total: f64 = cycles.iter().map(|c| c.count).sum();
        prop_assert_eq!(total, s.count);
        prop_assert_eq!(cycles.len() as u64, s.full_cycles + s.half_cycles);
        let residue: f64 = cycles.iter().filter(|c| c.residue).map(|c| c.count).sum();
        prop_assert_eq!(residue, s.residue_count);
        prop_assert_eq!(s.samples, x.len() as u64);
    }

    #[test]
    fn three_and_four_point_agree(x in signal(), h in prop_oneof![Just(0.0), 0.0..2.0f64]) {
        for rule in RULES {
            let three = count(&x, RainflowOptions { method: Method::ThreePoint, residue: rule, hysteresis: h });
            let four = count(&x, RainflowOptions { method: Method::FourPoint, residue: rule, hysteresis: h });
            // Same spectrum for every rule, same counts.
            prop_assert_eq!(spectrum(&three.0), spectrum(&four.0), "{:?}", rule);
            prop_assert_eq!(three.1.count, four.1.count);
        }
        // Every ASTM full cycle is a four-point full cycle (same reversals).
        let astm = count(&x, RainflowOptions { hysteresis: h, ..Default::default() }).0;
        let four = count(&x, RainflowOptions { method: Method::FourPoint, residue: ResidueRule::Discard, hysteresis: h }).0;
        for c in astm.iter().filter(|c| c.is_full()) {
            prop_assert!(four.contains(c));
        }
    }

    #[test]
    fn three_and_four_point_identical_without_ties(x in continuous_signal()) {
        // Without exact ties the full cycles are the same records, and the ASTM half cycles are
        // the consecutive pairs of the four-point residue.
        let astm = count(&x, RainflowOptions::default()).0;
        let mut rf = Rainflow::with_options(RainflowOptions { method: Method::FourPoint, residue: ResidueRule::Discard, hysteresis: 0.0 }).unwrap();
        let mut four = Vec::new();
        rf.push(&x, &mut four).unwrap();
        let (_, residue) = rf.finish_with_residue(&mut four);
        let mut full3: Vec<(usize, usize)> = astm.iter().filter(|c| c.is_full()).map(|c| (c.start, c.end)).collect();
        let mut full4: Vec<(usize, usize)> = four.iter().map(|c| (c.start, c.end)).collect();
        full3.sort_unstable();
        full4.sort_unstable();
        prop_assert_eq!(full3, full4);
        let halves: Vec<(usize, usize)> = astm.iter().filter(|c| !c.is_full()).map(|c| (c.start, c.end)).collect();
        let pairs: Vec<(usize, usize)> = residue.windows(2).map(|w| (w[0].index, w[1].index)).collect();
        prop_assert_eq!(halves, pairs);
    }

    #[test]
    fn repeated_residue_is_periodic(x in signal(), m in 0usize..2) {
        // The Repeated rule counts the periodic extension of the signal: counting two periods
        // gives exactly twice the spectrum of one, and ASTM §5.4.5 (slow reference, applied to
        // the whole reversal list) gives the same spectrum.
        let opts = RainflowOptions { method: METHODS[m], residue: ResidueRule::Repeated, hysteresis: 0.0 };
        let one = spectrum(&count(&x, opts).0);
        let two = spectrum(&count(&[x.clone(), x.clone()].concat(), opts).0);
        let doubled: BTreeMap<_, _> = one.iter().map(|(k, v)| (*k, 2.0 * v)).collect();
        prop_assert_eq!(&two, &doubled);
        let astm_545 = spectrum(&reference::repeating_history(&reference::reversals(&x)));
        prop_assert_eq!(&one, &astm_545);
        // Only full cycles.
        prop_assert!(count(&x, opts).0.iter().all(|c| c.count == 1.0));
    }

    #[test]
    fn hysteresis_keeps_cycles_larger_than_the_gate(
        x in prop::collection::vec(-1.0..1.0f64, 0..300).prop_map(cumsum),
        h in 0.01..1.5f64,
    ) {
        // Hysteresis filtering with gate h does not change the rainflow cycles with a range
        // larger than h. Pin the ends at the global extremes so that the start and end
        // treatment of the gate plays no role.
        let lo = x.iter().copied().fold(0.0f64, f64::min) - 2.0;
        let hi = x.iter().copied().fold(0.0f64, f64::max) + 2.0;
        let y = [vec![lo], x, vec![hi]].concat();
        let big = |h_gate: f64| {
            let opts = RainflowOptions { method: Method::FourPoint, residue: ResidueRule::HalfCycles, hysteresis: h_gate };
            let v: Vec<Cycle> = count(&y, opts).0.into_iter().filter(|c| c.range > h).collect();
            spectrum(&v)
        };
        prop_assert_eq!(big(0.0), big(h));
    }

    #[test]
    fn scaling_and_offset_invariance(x in signal(), e in -3i32..=3, offset in -50i32..50) {
        // Multiplying by a power of two is exact: same cycles with ranges and means scaled.
        let c = 2f64.powi(e);
        let opts = RainflowOptions::default();
        let base = count(&x, opts).0;
        let scaled = count(&x.iter().map(|v| v * c).collect::<Vec<_>>(), opts).0;
        prop_assert_eq!(base.len(), scaled.len());
        for (a, b) in base.iter().zip(&scaled) {
            prop_assert_eq!((a.range * c, a.mean * c, a.count, a.start, a.end), (b.range, b.mean, b.count, b.start, b.end));
        }
        // An integer offset on an integer-valued signal is exact: ranges unchanged, means shifted.
        let xi: Vec<f64> = x.iter().map(|v| v.round()).collect();
        let base = count(&xi, opts).0;
        let shifted = count(&xi.iter().map(|v| v + f64::from(offset)).collect::<Vec<_>>(), opts).0;
        prop_assert_eq!(base.len(), shifted.len());
        for (a, b) in base.iter().zip(&shifted) {
            prop_assert_eq!((a.range, a.mean + f64::from(offset), a.start, a.end), (b.range, b.mean, b.start, b.end));
        }
    }

    #[test]
    fn damage_is_monotone_in_amplitude(x in signal(), factor in 1.0..3.0f64, variant in 0usize..4, corr in 0usize..6) {
        // Scaling a stress history up (ranges and means by the same factor ≥ 1) never lowers
        // the damage, for every Miner variant and mean-stress correction.
        let below = [BelowKnee::Elementary, BelowKnee::Original, BelowKnee::Haibach, BelowKnee::Slope(7.0)][variant];
        let sn = SnCurve::new(StressMeasure::Range, 40e6, 2e6, 3.0, below).unwrap();
        let correction = [
            MeanStressCorrection::None,
            MeanStressCorrection::Goodman { ultimate_strength: 600e6 },
            MeanStressCorrection::Gerber { ultimate_strength: 600e6 },
            MeanStressCorrection::Soderberg { yield_strength: 400e6 },
            MeanStressCorrection::Swt,
            MeanStressCorrection::Fkm { sensitivity: 0.3 },
        ][corr];
        let stress: Vec<f64> = x.iter().map(|v| v * 1e6).collect(); // MPa-scale values in Pa
        let damage = |s: &[f64]| {
            let mut acc = DamageAccumulator::new(sn, correction).unwrap();
            count_into(s, RainflowOptions::default(), &mut acc).unwrap();
            acc.report()
        };
        let d1 = damage(&stress);
        let d2 = damage(&stress.iter().map(|v| v * factor).collect::<Vec<_>>());
        prop_assert!(d2.damage >= d1.damage, "{} < {}", d2.damage, d1.damage);
        prop_assert!((0.0..=1.0).contains(&d1.residue_share));
    }

    #[test]
    fn pseudo_damage_is_proportional_to_miner_damage(x in signal(), k in 1.0..8.0f64) {
        // For a single-slope curve without endurance limit and without mean-stress
        // correction, D = Σ n (ΔS/ΔS_D)^k / N_D = P / (N_D ΔS_D^k). Tolerance 1e-12 relative:
        // the two sums round differently (powf of a ratio versus powf then divide).
        let (cycles, _) = count(&x, RainflowOptions::default());
        let p = pseudo_damage(&cycles, k);
        let mut sink = PseudoDamage::new(k).unwrap();
        for c in &cycles {
            fatigue::CycleSink::cycle(&mut sink, c);
        }
        prop_assert_eq!(sink.total, p);
        let sn = SnCurve::new(StressMeasure::Range, 10.0, 1e6, k, BelowKnee::Elementary).unwrap();
        let mut acc = DamageAccumulator::new(sn, MeanStressCorrection::None).unwrap();
        for c in &cycles {
            fatigue::CycleSink::cycle(&mut acc, c);
        }
        let d = acc.report().damage;
        let expect = p / (1e6 * 10f64.powf(k));
        prop_assert!((d - expect).abs() <= 1e-12 * expect.abs().max(f64::MIN_POSITIVE), "{} vs {}", d, expect);
    }
}

proptest! {
    // Long signals: the hot loop works in blocks of 1024 samples; cross many block and chunk
    // boundaries. Fewer cases, each is longer.
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn long_signals_cross_blocks(
        x in prop_oneof![
            prop::collection::vec(-1.0..1.0f64, 0..6000).prop_map(cumsum),
            prop::collection::vec(-2i32..=2, 0..6000).prop_map(|v| cumsum(v.into_iter().map(f64::from).collect())),
        ],
        opts in options(),
        sizes in prop::collection::vec(1usize..3000, 1..6),
    ) {
        let whole = count(&x, opts);
        prop_assert_eq!(&whole, &count_chunked(&x, opts, &sizes));
        let slow = reference::rainflow(&x, opts);
        if opts.residue == ResidueRule::Repeated {
            prop_assert_eq!(spectrum(&whole.0), spectrum(&slow));
        } else {
            prop_assert_eq!(&whole.0, &slow);
        }
    }
}

proptest! {
    // The gated detector's fast path (blocks without plateau: the ungated turning points and
    // the block's last sample fed to the gate): long smooth and rough signals without ties,
    // gates from none to large, reversals (values and indices) and cycles against the
    // sample-by-sample reference, whole and chunked.
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn gated_long_signals_equal_reference(
        x in prop_oneof![
            prop::collection::vec(-1.0..1.0f64, 0..5000).prop_map(cumsum),
            (prop::collection::vec(-0.05..0.05f64, 0..5000), 0.001..0.2f64).prop_map(|(v, w)| {
                let n = cumsum(v);
                n.iter().enumerate().map(|(i, e)| 10.0 * (w * i as f64).sin() + e).collect()
            }),
        ],
        h in prop_oneof![Just(0.0), 0.0..0.5f64, 0.5..20.0f64],
        sizes in prop::collection::vec(1usize..3000, 1..6),
    ) {
        let fast = fatigue::reversals(&x, h).unwrap();
        let slow = if h > 0.0 { reference::reversals_with_hysteresis(&x, h) } else { reference::reversals(&x) };
        prop_assert_eq!(&fast, &slow);
        let opts = RainflowOptions { method: Method::ThreePoint, residue: ResidueRule::HalfCycles, hysteresis: h };
        let whole = count(&x, opts);
        prop_assert_eq!(&whole, &count_chunked(&x, opts, &sizes));
        prop_assert_eq!(&whole.0, &reference::rainflow(&x, opts));
    }
}

#[test]
fn empty_and_constant_signals_are_not_errors() {
    for x in [vec![], vec![2.5], vec![2.5; 10]] {
        for method in METHODS {
            for residue in RULES {
                let opts = RainflowOptions {
                    method,
                    residue,
                    hysteresis: 0.0,
                };
                let sn = SnCurve::new(StressMeasure::Range, 1.0, 1e6, 3.0, BelowKnee::Elementary)
                    .unwrap();
                let mut sink = (
                    Vec::new(),
                    DamageAccumulator::new(sn, MeanStressCorrection::Swt).unwrap(),
                );
                let s = count_into(&x, opts, &mut sink).unwrap();
                assert!(sink.0.is_empty());
                assert_eq!(sink.1.report().damage, 0.0);
                assert_eq!(sink.1.report().residue_share, 0.0);
                assert_eq!(s.count, 0.0);
                assert_eq!(s.reversals, u64::from(!x.is_empty()));
            }
        }
    }
}

#[test]
fn non_finite_samples_are_errors() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut rf = Rainflow::new(ResidueRule::HalfCycles);
        let mut v = Vec::new();
        rf.push(&[0.0, 1.0, 0.0], &mut v).unwrap();
        let e = rf.push(&[2.0, 1.0, bad, 3.0], &mut v).unwrap_err();
        match e {
            RainflowError::NonFinite { index, value } => {
                assert_eq!(index, 5);
                assert!(value.is_nan() || value.is_infinite());
            }
            other => panic!("unexpected {other:?}"),
        }
        // The bad chunk was rejected whole; counting goes on as if it had not been pushed.
        rf.push(&[2.0], &mut v).unwrap();
        rf.finish(&mut v);
        let (want, _) = count(&[0.0, 1.0, 0.0, 2.0], RainflowOptions::default());
        assert_eq!(v.len(), want.len());
        assert!(e.to_string().contains("sample 5"));
    }
    let e = Rainflow::with_options(RainflowOptions {
        hysteresis: -1.0,
        ..Default::default()
    })
    .unwrap_err();
    assert!(matches!(e, RainflowError::Param(ref p) if p.key == "hysteresis"));
}
