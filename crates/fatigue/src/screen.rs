//! The most damaged of many locations without counting every one of them.
//!
//! A study or an optimisation often needs only the weakest location of a structure, and most
//! of a frame's thousands of recovery points are far from it. This module bounds each
//! location's damage from above by a cheap pass over its stress, then counts only the
//! locations whose bound can reach the largest damage found. The result is exact: the
//! counted locations get bit for bit the results of [`MultiDamage`], and every location left
//! out is proved less damaged than the most damaged one.
//!
//! **The bound.** Let `s` be a location's counted stress, `R = max s − min s` its range and
//! `V = Σ_t |s(t+1) − s(t)|` its total variation ([`Envelope`]). Every rainflow cycle has a
//! range `r ≤ R`. The counted reversals are a subsequence of the samples (the hysteresis gate
//! only drops some), so their variation `V_rev ≤ V`. A full cycle closed by the three- or
//! four-point rule takes two excursions of its range `r` out of the reversal sequence (the
//! ranges on each side are not smaller, so `|a−b| + |b−c| + |c−d|` becomes `|a−d|`, which is
//! `2r` less), and the residue's half cycles are what is left, so
//!
//! ```text
//! Σ_full 2 r + Σ_half r = V_rev ≤ V.
//! ```
//!
//! When the damage of one full cycle `d(r) = 1 / N(r)` grows at least linearly, i.e. `d(r)/r`
//! does not decrease (no mean-stress correction and every S-N slope `≥ 1`; an endurance limit
//! or cut-off only sets `d` to zero below a stress), then for cycles of count `n_i`
//!
//! ```text
//! D = Σ n_i d(r_i) ≤ (d(R) / R) Σ n_i r_i ≤ (d(R) / R) · V / 2
//! ```
//!
//! for half-cycle or discarded residues. The repeated residue closes the residue (variation
//! `V_res`) twice over into full cycles: the doubled sequence varies by at most `2 V_res + R`
//! and each closed cycle takes `2r` of it, so with the full cycles of the pass
//! (`Σ r ≤ (V_rev − V_res) / 2`) there `Σ n r ≤ V_rev / 2 + V_res / 2 + R / 2 ≤ V + R / 2` and
//! `D ≤ (d(R) / R) (V + R / 2)`. Where the bound does not apply (a mean-stress correction, a
//! slope below 1) it is infinite and the location is counted.
//!
//! A location is left out only when its bound times `1 +` [`BOUND_MARGIN`] is below the
//! largest damage counted; the margin covers the rounding of `V` (a sum of up to 10^9 terms
//! has a relative error far below 1e-6) and of the damage sum.

use crate::cycle::Cycle;
use crate::damage::DamageAccumulator;
use crate::meanstress::MeanStressCorrection;
use crate::multiaxial::Combination;
use crate::rainflow::RainflowOptions;
use crate::residue::ResidueRule;
use crate::superpose::{
    Envelope, Isa, LocationDamage, MultiDamage, StressEnvelopes, SuperposeError, Superposition,
};

/// Relative margin of a bound before it may exclude a location [-].
pub const BOUND_MARGIN: f64 = 1e-6;

/// Locations counted first (those with the largest bounds), to find a damage to compare the
/// other bounds with.
pub const FIRST_COUNT: usize = 16;

/// Whether the linear-growth bound applies to a damage accumulator: no mean-stress
/// correction and every slope of its S-N curve at least 1.
pub fn bound_applies(acc: &DamageAccumulator) -> bool {
    let c = acc.curve();
    *acc.correction() == MeanStressCorrection::None
        && c.slope >= 1.0
        && c.slope_below_knee().is_none_or(|k2| k2 >= 1.0)
}

/// Upper bound of the Miner damage a location with the stress envelope `env` can reach
/// under `acc` and the residue rule `residue` (see the [module docs](self)) [-]; infinite
/// where the bound does not apply or the envelope is not finite.
pub fn damage_bound(acc: &DamageAccumulator, residue: ResidueRule, env: &Envelope) -> f64 {
    if !bound_applies(acc) || !env.variation.is_finite() {
        return f64::INFINITY;
    }
    let r = env.range();
    if !r.is_finite() {
        return f64::INFINITY;
    }
    if r == 0.0 || env.variation == 0.0 {
        return 0.0;
    }
    let per_range = acc.damage_of(&Cycle::between(0, 0.0, 1, r, 1.0, false)) / r;
    let sum_nr = match residue {
        ResidueRule::HalfCycles | ResidueRule::Discard => 0.5 * env.variation,
        ResidueRule::Repeated => env.variation + 0.5 * r,
    };
    let b = per_range * sum_nr;
    if b.is_nan() { f64::INFINITY } else { b }
}

/// The outcome of [`most_damaged`].
#[derive(Debug, Clone, PartialEq)]
pub struct Screening {
    /// Per location: its result (those of [`MultiDamage`], bit for bit), or `None` where the
    /// bound proved it less damaged than the most damaged location.
    pub results: Vec<Option<LocationDamage>>,
    /// Per location: the tightest damage bound computed [-] (never NaN: infinite where none
    /// applies): the exact envelope's where it was computed, the coarse one elsewhere.
    pub bounds: Vec<f64>,
    /// Per location: the exact stress envelope, where it was computed (the locations the
    /// coarse bound could not exclude).
    pub envelopes: Vec<Option<Envelope>>,
}

impl Screening {
    /// Number of locations counted.
    pub fn counted(&self) -> usize {
        self.results.iter().filter(|r| r.is_some()).count()
    }

    /// The counted location with the largest damage (the first in location order on a
    /// tie), with its result.
    pub fn most_damaged(&self) -> Option<(usize, &LocationDamage)> {
        let mut best: Option<(usize, &LocationDamage)> = None;
        for (k, r) in self.results.iter().enumerate() {
            if let Some(r) = r
                && best.is_none_or(|(_, b)| r.damage.damage > b.damage.damage)
            {
                best = Some((k, r));
            }
        }
        best
    }
}

/// Counts the locations `rows` of `sup` over the whole of `loads` with [`MultiDamage`].
fn count_rows(
    sup: &Superposition,
    damage: &[DamageAccumulator],
    options: RainflowOptions,
    loads: &[&[f64]],
    rows: &[usize],
    parallel: bool,
) -> Result<Vec<LocationDamage>, SuperposeError> {
    if rows.is_empty() {
        return Ok(Vec::new());
    }
    let sub = sup.select(rows)?;
    let accs: Vec<DamageAccumulator> = if damage.len() == 1 {
        damage.to_vec()
    } else {
        rows.iter()
            .map(|&k| {
                damage.get(k).cloned().ok_or(SuperposeError::Shape {
                    what: "damage".into(),
                    expected: sup.locations(),
                    found: damage.len(),
                })
            })
            .collect::<Result<_, _>>()?
    };
    // A location named by an error is the table's, not the subset's.
    let table_location = |e: SuperposeError| match e {
        SuperposeError::Rainflow { location, source } => SuperposeError::Rainflow {
            location: rows.get(location).copied().unwrap_or(location),
            source,
        },
        other => other,
    };
    let mut md = MultiDamage::new(sub, accs, options).map_err(table_location)?;
    md.set_parallel(parallel);
    md.push_held(loads).map_err(table_location)?;
    Ok(md.finish())
}

/// Samples per block of the coarse bound.
pub const COARSE_BLOCK: usize = 32;

/// Per channel and block of [`COARSE_BLOCK`] samples (`[j · blocks + b]`): the lowest and
/// highest shifted load `x = F_j + o_j` over the block's samples and the sample before it,
/// the larger magnitude of the two, and the variation over the steps from that sample to the
/// block's last; per block the number of those steps.
struct ChannelBlocks {
    blocks: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    mag: Vec<f64>,
    tv: Vec<f64>,
    steps: Vec<f64>,
}

impl ChannelBlocks {
    fn new(offsets: &[f64], loads: &[&[f64]]) -> Self {
        let ch = loads.len();
        let n = loads.first().map_or(0, |c| c.len());
        let blocks = n.div_ceil(COARSE_BLOCK);
        let mut out = ChannelBlocks {
            blocks,
            lo: vec![f64::INFINITY; blocks * ch],
            hi: vec![f64::NEG_INFINITY; blocks * ch],
            mag: vec![0.0; blocks * ch],
            tv: vec![0.0; blocks * ch],
            steps: vec![0.0; blocks],
        };
        for b in 0..blocks {
            let from = (b * COARSE_BLOCK).saturating_sub(1);
            let to = ((b + 1) * COARSE_BLOCK).min(n);
            out.steps[b] = (to - from - 1) as f64;
            for (j, (col, &o)) in loads.iter().zip(offsets).enumerate() {
                let xs = col.get(from..to).unwrap_or(&[]);
                let (mut lo, mut hi, mut tv) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
                let mut last = f64::NAN;
                for &f in xs {
                    // the kernel's shifted load, the same rounding
                    let x = f + o;
                    lo = lo.min(x);
                    hi = hi.max(x);
                    if !last.is_nan() {
                        tv += (x - last).abs();
                    }
                    last = x;
                }
                let at = j * blocks + b;
                out.lo[at] = lo;
                out.hi[at] = hi;
                out.mag[at] = lo.abs().max(hi.abs());
                out.tv[at] = tv;
            }
        }
        out
    }
}

/// An envelope that contains location `k`'s counted stress, from the channels' block
/// statistics alone (no stress computed): per block the superposition interval
/// `[Σ c⁺ lo + c⁻ hi, Σ c⁺ hi + c⁻ lo]` (`c⁺ = max(c, 0)`, `c⁻ = min(c, 0)`), widened by 1e-12
/// of `Σ |c| max(|lo|, |hi|)` (far more than the rounding of these sums and of the kernel's),
/// and the variation bound `Σ_j |c_kj| V_j` (triangle inequality). For an abs-max principal
/// beam point, `p ∈ [σ − |τ|, σ + |τ|]`; on a step where σ keeps its sign p moves by at most
/// `|Δσ| + |Δτ|` (each branch `σ/2 ± √(σ²/4 + τ²)` is 1-Lipschitz in σ and in τ), and on a
/// step where σ changes sign by at most `2|Δσ| + |Δτ| + 2|τ|` (the branches differ by
/// `2√(σ²/4 + τ²) ≤ |σ| + 2|τ|`, and `|σ| ≤ |Δσ|` at such a step), so a block whose σ
/// interval holds zero is charged `2 V_σ + V_τ + 2 max|τ| · steps`. `None` for the von Mises
/// combinations.
fn coarse_envelope(
    sup: &Superposition,
    k: usize,
    cb: &ChannelBlocks,
    isa: Isa,
) -> Option<Envelope> {
    let c = sup.normal_row(k)?;
    let (d, principal) = match sup.combination_of(k) {
        Combination::Normal => (None, false),
        Combination::AbsMaxPrincipal => (Some(sup.shear_row(k)?), true),
        _ => return None,
    };
    let env = match isa {
        // SAFETY: `Isa::detect` found the feature on this CPU.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { coarse_avx512(c, d, principal, cb) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { coarse_avx2(c, d, principal, cb) },
        Isa::Base => coarse_lanes::<2>(c, d, principal, cb),
    };
    env.variation.is_finite().then_some(env)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn coarse_avx512(c: &[f64], d: Option<&[f64]>, principal: bool, cb: &ChannelBlocks) -> Envelope {
    coarse_lanes::<8>(c, d, principal, cb)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn coarse_avx2(c: &[f64], d: Option<&[f64]>, principal: bool, cb: &ChannelBlocks) -> Envelope {
    coarse_lanes::<4>(c, d, principal, cb)
}

/// [`coarse_envelope`] with `L` blocks at a time.
#[inline(always)]
fn coarse_lanes<const L: usize>(
    c: &[f64],
    d: Option<&[f64]>,
    principal: bool,
    cb: &ChannelBlocks,
) -> Envelope {
    let nb = cb.blocks;
    // (without shear the τ sums are not used: any row of the right length will do)
    let d = d.unwrap_or(c);
    let mut lo_acc = [f64::INFINITY; L];
    let mut hi_acc = [f64::NEG_INFINITY; L];
    let mut v_acc = [0.0f64; L];
    let mut b0 = 0;
    while b0 < nb {
        let w = L.min(nb - b0);
        let mut s = [[0.0f64; L]; 4];
        let mut t = [[0.0f64; L]; 4];
        for (j, (&cj, &dj)) in c.iter().zip(d).enumerate() {
            let at = j * nb + b0;
            let (Some(lo), Some(hi), Some(mag), Some(tv)) = (
                cb.lo.get(at..at + w),
                cb.hi.get(at..at + w),
                cb.mag.get(at..at + w),
                cb.tv.get(at..at + w),
            ) else {
                break;
            };
            let (cp, cm, ca) = (cj.max(0.0), cj.min(0.0), cj.abs());
            let (dp, dm, da) = (dj.max(0.0), dj.min(0.0), dj.abs());
            for l in 0..w {
                s[0][l] += cp * lo[l] + cm * hi[l];
                s[1][l] += cp * hi[l] + cm * lo[l];
                s[2][l] += ca * tv[l];
                s[3][l] += ca * mag[l];
                t[0][l] += dp * lo[l] + dm * hi[l];
                t[1][l] += dp * hi[l] + dm * lo[l];
                t[2][l] += da * tv[l];
                t[3][l] += da * mag[l];
            }
        }
        let steps = cb.steps.get(b0..b0 + w).unwrap_or(&[]);
        for l in 0..w.min(steps.len()) {
            let (spad, tpad) = (1e-12 * s[3][l], 1e-12 * t[3][l]);
            let (slo, shi, sv) = (s[0][l] - spad, s[1][l] + spad, s[2][l] * (1.0 + 1e-12));
            let (lo, hi, v) = if principal {
                let (tlo, thi, tv) = (t[0][l] - tpad, t[1][l] + tpad, t[2][l] * (1.0 + 1e-12));
                let tm = tlo.abs().max(thi.abs());
                let keeps_sign = (slo > 0.0) | (shi < 0.0);
                let v = if keeps_sign {
                    sv + tv
                } else {
                    2.0 * sv + tv + 2.0 * tm * steps[l]
                };
                (slo - tm, shi + tm, v)
            } else {
                (slo, shi, sv)
            };
            lo_acc[l] = lo_acc[l].min(lo);
            hi_acc[l] = hi_acc[l].max(hi);
            v_acc[l] += v;
        }
        b0 += w;
    }
    let mut env = Envelope {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        variation: 0.0,
    };
    for l in 0..L {
        env.min = env.min.min(lo_acc[l]);
        env.max = env.max.max(hi_acc[l]);
        env.variation += v_acc[l];
    }
    env
}

/// The most damaged locations of `sup` under the held `loads` (`loads[j]` channel j's whole
/// signal), with `damage` one accumulator per location or one for all, in three rounds:
///
/// 1. a coarse [`damage_bound`] of every location from the channels' block statistics
///    ([`COARSE_BLOCK`] samples; no stress computed), and [`MultiDamage`] on the
///    [`FIRST_COUNT`] largest;
/// 2. the exact envelope ([`StressEnvelopes`]) of every other location whose coarse bound
///    can reach the largest damage counted, and [`MultiDamage`] on the [`FIRST_COUNT`]
///    largest exact bounds among them;
/// 3. [`MultiDamage`] on every remaining location whose exact bound can reach the largest
///    damage counted.
///
/// See the [module docs](self).
pub fn most_damaged(
    sup: &Superposition,
    damage: &[DamageAccumulator],
    options: RainflowOptions,
    loads: &[&[f64]],
    parallel: bool,
) -> Result<Screening, SuperposeError> {
    let m = sup.locations();
    if damage.len() != 1 && damage.len() != m {
        return Err(SuperposeError::Shape {
            what: "damage".into(),
            expected: m,
            found: damage.len(),
        });
    }
    if loads.len() != sup.channels() {
        return Err(SuperposeError::Shape {
            what: "loads".into(),
            expected: sup.channels(),
            found: loads.len(),
        });
    }
    let acc = |k: usize| damage.get(k).or(damage.first());
    let bound_of = |k: usize, e: &Envelope| {
        acc(k).map_or(f64::INFINITY, |a| damage_bound(a, options.residue, e))
    };
    let mut results: Vec<Option<LocationDamage>> = vec![None; m];
    let mut best = f64::NEG_INFINITY;
    let mut count = |rows: &[usize], results: &mut Vec<Option<LocationDamage>>| {
        let got = count_rows(sup, damage, options, loads, rows, parallel)?;
        for (&k, r) in rows.iter().zip(got) {
            best = best.max(r.damage.damage);
            results[k] = Some(r);
        }
        Ok::<f64, SuperposeError>(best)
    };
    let by_bound_desc = |bounds: &[f64], rows: &mut Vec<usize>| {
        rows.sort_by(|&a, &b| bounds[b].total_cmp(&bounds[a]).then(a.cmp(&b)));
    };
    // 1. coarse bounds
    let cb = ChannelBlocks::new(sup.offsets(), loads);
    let isa = Isa::detect();
    let mut bounds: Vec<f64> = (0..m)
        .map(|k| coarse_envelope(sup, k, &cb, isa).map_or(f64::INFINITY, |e| bound_of(k, &e)))
        .collect();
    let mut order: Vec<usize> = (0..m).collect();
    by_bound_desc(&bounds, &mut order);
    let first: Vec<usize> = order.iter().copied().take(FIRST_COUNT).collect();
    let best1 = count(&first, &mut results)?;
    // 2. exact envelopes where the coarse bound cannot exclude the location
    let mut cand: Vec<usize> = order
        .iter()
        .copied()
        .skip(FIRST_COUNT)
        .filter(|&k| bounds[k] * (1.0 + BOUND_MARGIN) >= best1)
        .collect();
    let mut envelopes: Vec<Option<Envelope>> = vec![None; m];
    if !cand.is_empty() {
        let mut env = StressEnvelopes::new(sup.select(&cand)?);
        env.set_parallel(parallel);
        env.push_held(loads)?;
        for (&k, e) in cand.iter().zip(env.finish()) {
            bounds[k] = bounds[k].min(bound_of(k, &e));
            envelopes[k] = Some(e);
        }
    }
    by_bound_desc(&bounds, &mut cand);
    let second: Vec<usize> = cand.iter().copied().take(FIRST_COUNT).collect();
    let best2 = count(&second, &mut results)?;
    // 3. every other candidate whose exact bound can reach the largest damage
    let third: Vec<usize> = cand
        .iter()
        .copied()
        .skip(FIRST_COUNT)
        .filter(|&k| bounds[k] * (1.0 + BOUND_MARGIN) >= best2)
        .collect();
    count(&third, &mut results)?;
    Ok(Screening {
        results,
        bounds,
        envelopes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multiaxial::Combination;
    use crate::rainflow::Method;
    use crate::sn::{BelowKnee, SnCurve, StressMeasure};
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha20Rng;

    /// Loads [N]: per channel a random walk, a sine and white noise mixed with random
    /// weights, so that the locations' stresses range from smooth to rough.
    fn loads(channels: usize, n: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        (0..channels)
            .map(|j| {
                let (a, b, c) = (
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                );
                let mut x = 0.0;
                (0..n)
                    .map(|t| {
                        x += 2.0 * rng.random::<f64>() - 1.0;
                        let w = (t as f64 * 0.01 * (j + 1) as f64).sin();
                        1e3 * (a * x + 30.0 * b * w + 10.0 * c * (2.0 * rng.random::<f64>() - 1.0))
                    })
                    .collect()
            })
            .collect()
    }

    /// `m` beam points (normal and shear coefficients spread over four decades, so that
    /// damages spread widely) with the combinations cycling through `combs`.
    fn superposition(m: usize, ch: usize, seed: u64, combs: &[Combination]) -> Superposition {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        let mut coef = |_: usize| {
            let scale = 10f64.powf(-4.0 * rng.random::<f64>());
            scale * 400.0 * (2.0 * rng.random::<f64>() - 1.0)
        };
        let normal: Vec<f64> = (0..m * ch).map(&mut coef).collect();
        let shear: Vec<f64> = (0..m * ch).map(&mut coef).collect();
        let comb = (0..m).map(|k| combs[k % combs.len()]).collect();
        Superposition::new(ch, normal, vec![500.0; ch])
            .unwrap()
            .with_shear(shear, comb)
            .unwrap()
    }

    fn curve(variant: usize, slope: f64) -> DamageAccumulator {
        let below = [
            BelowKnee::Elementary,
            BelowKnee::Original,
            BelowKnee::Haibach,
            BelowKnee::Slope(slope + 2.0),
        ][variant % 4];
        let mut sn = SnCurve::new(StressMeasure::Range, 40e6, 5e6, slope, below).unwrap();
        if variant >= 4 {
            sn = sn.with_cutoff(20e6).unwrap();
        }
        DamageAccumulator::new(sn, MeanStressCorrection::None).unwrap()
    }

    fn full(
        sup: &Superposition,
        damage: &[DamageAccumulator],
        options: RainflowOptions,
        loads: &[&[f64]],
    ) -> Vec<LocationDamage> {
        let mut md = MultiDamage::new(sup.clone(), damage.to_vec(), options).unwrap();
        md.push_chunk(loads).unwrap();
        md.finish()
    }

    const ALL: [Combination; 3] = [
        Combination::AbsMaxPrincipal,
        Combination::Normal,
        Combination::SignedVonMises,
    ];

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// The bound is never below the counted damage, for every residue rule, method,
        /// gate, S-N variant (cut-off, Miner original, Haibach, a second slope) and
        /// combination: damage <= bound (1 + 1e-12), the 1e-12 the damage sum's rounding.
        #[test]
        fn val_damage_bound_is_an_upper_bound(
            seed in 0u64..1000,
            variant in 0usize..8,
            slope in 1.0..7.0f64,
            residue in 0usize..3,
            four in any::<bool>(),
            gate in prop_oneof![Just(0.0), 0.0..5e6f64],
        ) {
            let n = 3000;
            let ld = loads(3, n, seed);
            let cols: Vec<&[f64]> = ld.iter().map(|c| &c[..]).collect();
            let sup = superposition(24, 3, seed + 1, &ALL);
            let acc = curve(variant, slope);
            let opts = RainflowOptions {
                method: if four { Method::FourPoint } else { Method::ThreePoint },
                residue: [ResidueRule::HalfCycles, ResidueRule::Repeated, ResidueRule::Discard][residue],
                hysteresis: gate,
            };
            let got = full(&sup, std::slice::from_ref(&acc), opts, &cols);
            let mut env = StressEnvelopes::new(sup.clone());
            env.push_chunk(&cols).unwrap();
            let cb = ChannelBlocks::new(sup.offsets(), &cols);
            let isa = Isa::detect();
            for (k, (r, e)) in got.iter().zip(env.finish()).enumerate() {
                prop_assert_eq!(e.min, r.min);
                prop_assert_eq!(e.max, r.max);
                let b = damage_bound(&acc, opts.residue, &e);
                prop_assert!(r.damage.damage <= b * (1.0 + 1e-12),
                    "location {k}: damage {} above the bound {b}", r.damage.damage);
                // The coarse envelope contains the exact one, so its bound holds too.
                if let Some(c) = coarse_envelope(&sup, k, &cb, isa) {
                    prop_assert!(c.min <= e.min && c.max >= e.max, "location {k}: {c:?} {e:?}");
                    prop_assert!(c.variation >= e.variation, "location {k}: {c:?} {e:?}");
                    let bc = damage_bound(&acc, opts.residue, &c);
                    prop_assert!(r.damage.damage <= bc * (1.0 + 1e-12));
                } else {
                    prop_assert_eq!(sup.combination_of(k), Combination::SignedVonMises);
                }
            }
        }
    }

    /// The screened results against counting every location: the counted ones bit for bit,
    /// the most damaged one among them, every left-out one truly below it; and some are
    /// left out (the test would pass vacuously otherwise). On several thread settings and
    /// with per-location curves.
    #[test]
    fn val_most_damaged_equals_counting_every_location() {
        let n = 20_000;
        for seed in 0..4u64 {
            let ld = loads(4, n, 100 + seed);
            let cols: Vec<&[f64]> = ld.iter().map(|c| &c[..]).collect();
            let combs: &[Combination] = if seed % 2 == 0 {
                &[Combination::AbsMaxPrincipal]
            } else {
                &ALL
            };
            let sup = superposition(203, 4, seed, combs);
            let accs: Vec<DamageAccumulator> = (0..203)
                .map(|k| curve(k % 8, 3.0 + (k % 3) as f64))
                .collect();
            let opts = RainflowOptions {
                hysteresis: 1e5,
                ..RainflowOptions::default()
            };
            let all = full(&sup, &accs, opts, &cols);
            let best = all.iter().map(|r| r.damage.damage).fold(0.0, f64::max);
            assert!(best > 0.0);
            for parallel in [false, true] {
                let s = most_damaged(&sup, &accs, opts, &cols, parallel).unwrap();
                let (k, r) = s.most_damaged().unwrap();
                assert_eq!(r.damage.damage, best, "seed {seed}");
                assert_eq!(*r, all[k]);
                for (j, (got, want)) in s.results.iter().zip(&all).enumerate() {
                    match got {
                        Some(g) => assert_eq!(g, want, "location {j}"),
                        None => assert!(want.damage.damage < best, "location {j}"),
                    }
                    assert!(want.damage.damage <= s.bounds[j] * (1.0 + 1e-12));
                }
                assert!(
                    s.counted() < 203,
                    "seed {seed}: nothing left out ({} counted)",
                    s.counted()
                );
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Random tables (65-300 locations of 1-7 channels, combinations mixed or not,
        /// per-location or shared curves, every residue rule, gates) and loads: the screened
        /// result against counting every location, as in
        /// `val_most_damaged_equals_counting_every_location`.
        #[test]
        fn val_screened_equals_full_on_random_tables(
            seed in 0u64..10_000,
            m in 65usize..300,
            ch in 1usize..7,
            n in prop_oneof![Just(1usize), 2usize..200, 1000usize..12_000],
            mixed in any::<bool>(),
            shared in any::<bool>(),
            residue in 0usize..3,
            gate in prop_oneof![Just(0.0), 1e4..1e6f64],
        ) {
            let ld = loads(ch, n, seed);
            let cols: Vec<&[f64]> = ld.iter().map(|c| &c[..]).collect();
            let combs: &[Combination] = if mixed { &ALL } else { &[Combination::AbsMaxPrincipal] };
            let sup = superposition(m, ch, seed ^ 0x5eed, combs);
            let accs: Vec<DamageAccumulator> = if shared {
                vec![curve(seed as usize % 8, 3.0)]
            } else {
                (0..m).map(|k| curve(k % 8, 1.0 + (k % 5) as f64)).collect()
            };
            let opts = RainflowOptions {
                residue: [ResidueRule::HalfCycles, ResidueRule::Repeated, ResidueRule::Discard][residue],
                hysteresis: gate,
                ..RainflowOptions::default()
            };
            let all = full(&sup, &accs, opts, &cols);
            let best = all.iter().map(|r| r.damage.damage).fold(0.0, f64::max);
            let s = most_damaged(&sup, &accs, opts, &cols, seed % 2 == 0).unwrap();
            for (j, (got, want)) in s.results.iter().zip(&all).enumerate() {
                match got {
                    Some(g) => prop_assert_eq!(g, want, "location {}", j),
                    None => prop_assert!(want.damage.damage < best, "location {}", j),
                }
                prop_assert!(want.damage.damage <= s.bounds[j] * (1.0 + 1e-12));
            }
            if best > 0.0 {
                let (_, r) = s.most_damaged().unwrap();
                prop_assert_eq!(r.damage.damage, best);
            }
        }
    }

    /// A mean-stress correction or a slope below 1 has no bound: every location is counted.
    #[test]
    fn without_a_bound_every_location_is_counted() {
        let ld = loads(2, 4000, 7);
        let cols: Vec<&[f64]> = ld.iter().map(|c| &c[..]).collect();
        let sup = superposition(40, 2, 3, &ALL);
        let sn = SnCurve::new(StressMeasure::Range, 40e6, 5e6, 3.0, BelowKnee::Elementary).unwrap();
        let goodman = DamageAccumulator::new(
            sn,
            MeanStressCorrection::Goodman {
                ultimate_strength: 1e9,
            },
        )
        .unwrap();
        let shallow = DamageAccumulator::new(
            SnCurve::new(StressMeasure::Range, 40e6, 5e6, 0.8, BelowKnee::Elementary).unwrap(),
            MeanStressCorrection::None,
        )
        .unwrap();
        for acc in [goodman, shallow] {
            assert!(!bound_applies(&acc));
            let s = most_damaged(
                &sup,
                std::slice::from_ref(&acc),
                RainflowOptions::default(),
                &cols,
                false,
            )
            .unwrap();
            assert_eq!(s.counted(), 40);
            assert_eq!(
                s.results.iter().map(|r| r.unwrap()).collect::<Vec<_>>(),
                full(&sup, &[acc], RainflowOptions::default(), &cols)
            );
        }
    }

    /// The bound is tight when every cycle has the full range: a triangle wave between 0 and
    /// 100 MPa with k full cycles, counted by the kernel (half-cycle residue, no gate), has
    /// the damage `V/2 · d(R)/R` to rounding, for any slope; so the factor 1/2 is pinned (a
    /// smaller one fails here). NaN variation gives no bound, a flat signal a zero one.
    #[test]
    fn val_bound_is_tight_for_equal_cycles() {
        let k = 50;
        let wave: Vec<f64> = (0..=2 * k)
            .map(|i| if i % 2 == 0 { 0.0 } else { 100e6 })
            .collect();
        let sup = Superposition::new(1, vec![1.0], vec![0.0]).unwrap();
        for (variant, slope) in [(0, 1.0), (0, 3.0), (2, 5.0), (5, 4.0)] {
            let acc = curve(variant, slope);
            let opts = RainflowOptions::default();
            let got = full(&sup, std::slice::from_ref(&acc), opts, &[&wave[..]]);
            let mut env = StressEnvelopes::new(sup.clone());
            env.push_chunk(&[&wave[..]]).unwrap();
            let e = env.finish()[0];
            assert_eq!((e.range(), e.variation), (100e6, 2.0 * k as f64 * 100e6));
            let b = damage_bound(&acc, ResidueRule::HalfCycles, &e);
            let d = got[0].damage.damage;
            assert!(d > 0.0);
            assert!(
                (b - d).abs() <= 1e-12 * d,
                "slope {slope}: bound {b}, damage {d}"
            );
        }
        let acc = curve(0, 3.0);
        let env = Envelope {
            min: 0.0,
            max: 100e6,
            variation: 1e9,
        };
        let nan = Envelope {
            variation: f64::NAN,
            ..env
        };
        assert_eq!(
            damage_bound(&acc, ResidueRule::HalfCycles, &nan),
            f64::INFINITY
        );
        let flat = Envelope {
            min: 5.0,
            max: 5.0,
            variation: 0.0,
        };
        assert_eq!(damage_bound(&acc, ResidueRule::Repeated, &flat), 0.0);
    }

    /// The most damaged location is not among the [`FIRST_COUNT`] largest bounds: twenty
    /// locations see a fine zig-zag (±1 MPa at every sample) with one 60 MPa spike, whose
    /// range and variation make their bounds large though their damage is small; the last
    /// one sees ten cycles of a sine of 100 MPa range. The second round of counting must find it.
    #[test]
    fn val_second_round_finds_a_location_outside_the_largest_bounds() {
        let n = 20_000;
        let zig: Vec<f64> = (0..n)
            .map(|t| {
                let spike = if t == n / 2 { 60e6 } else { 0.0 };
                spike + if t % 2 == 0 { 1e6 } else { -1e6 }
            })
            .collect();
        let sine: Vec<f64> = (0..n)
            .map(|t| 50e6 * (2.0 * std::f64::consts::PI * 10.0 * t as f64 / n as f64).sin())
            .collect();
        let mut coef = Vec::new();
        for k in 0..20 {
            coef.extend([1.0 + 0.01 * k as f64, 0.0]);
        }
        coef.extend([0.0, 1.0]);
        let sup = Superposition::new(2, coef, vec![0.0, 0.0]).unwrap();
        let acc = curve(0, 3.0);
        let opts = RainflowOptions::default();
        let cols = [&zig[..], &sine[..]];
        let s = most_damaged(&sup, std::slice::from_ref(&acc), opts, &cols, false).unwrap();
        let mut sorted = s.bounds.clone();
        sorted.sort_by(|a, b| b.total_cmp(a));
        assert!(
            s.bounds[20] < sorted[FIRST_COUNT - 1],
            "the sine's bound is among the first"
        );
        let (k, r) = s.most_damaged().unwrap();
        assert_eq!(k, 20);
        let all = full(&sup, std::slice::from_ref(&acc), opts, &cols);
        assert_eq!(*r, all[20]);
        assert!(
            all.iter()
                .take(20)
                .all(|a| a.damage.damage < r.damage.damage)
        );
    }
}
