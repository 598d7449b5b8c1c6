//! Palmgren–Miner damage, accumulated cycle by cycle (no cycle storage).
//!
//! `D = Σ n_i / N_i`: each cycle contributes its count n (1 or ½) divided by the life N at its
//! stress. Per cycle the [`DamageAccumulator`] takes the amplitude S_a = ΔS/2 and the mean
//! S_m, applies the mean-stress correction to get the equivalent fully reversed amplitude
//! S_ar, converts S_ar to the S-N curve's measure (2·S_ar for a range curve) and reads N
//! from the curve. Failure is predicted at D = 1.

use serde::{Deserialize, Serialize};

use crate::cycle::{Cycle, CycleSink};
use crate::error::ParamError;
use crate::meanstress::MeanStressCorrection;
use crate::sn::SnCurve;

/// Miner sum of `(n_i, N_i)` pairs (applied cycles, cycles to failure): `Σ n_i / N_i` [-].
/// Pairs with N_i = ∞ contribute nothing.
pub fn miner_sum<I: IntoIterator<Item = (f64, f64)>>(blocks: I) -> f64 {
    blocks.into_iter().map(|(n, life)| n / life).sum()
}

/// Result of a damage accumulation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DamageReport {
    /// Miner damage D = Σ n/N [-] (failure at 1).
    pub damage: f64,
    /// Part of `damage` due to residue cycles [-].
    pub residue_damage: f64,
    /// `residue_damage / damage` [-], 0 when there is no damage.
    pub residue_share: f64,
    /// Σ count of the cycles received \[cycles\].
    pub cycles: f64,
    /// Σ count of the residue cycles received \[cycles\].
    pub residue_cycles: f64,
    /// Cycles whose mean stress reached the static strength of the mean-stress correction
    /// (each makes the damage infinite) [-].
    pub beyond_static_strength: u64,
}

/// A [`CycleSink`] that accumulates Miner damage for one S-N curve and mean-stress
/// correction.
///
/// ```
/// use fatigue::{DamageAccumulator, SnCurve, StressMeasure, BelowKnee, MeanStressCorrection, Rainflow, ResidueRule};
/// let sn = SnCurve::new(StressMeasure::Range, 100e6, 2e6, 3.0, BelowKnee::Haibach)?;
/// let mut damage = DamageAccumulator::new(sn, MeanStressCorrection::None)?;
/// let mut rf = Rainflow::new(ResidueRule::HalfCycles);
/// rf.push(&[0.0, 200e6, 0.0, 200e6, 0.0], &mut damage)?;
/// rf.finish(&mut damage);
/// // two full ranges of 200 MPa, N = 2.5e5 each
/// assert!((damage.report().damage - 2.0 / 2.5e5).abs() < 1e-18);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct DamageAccumulator {
    curve: SnCurve,
    correction: MeanStressCorrection,
    report: DamageReport,
}

impl DamageAccumulator {
    /// A new accumulator; validates the curve and the correction (keys `sn.*`,
    /// `mean_stress.*`).
    pub fn new(curve: SnCurve, correction: MeanStressCorrection) -> Result<Self, ParamError> {
        curve.validate()?;
        correction.validate()?;
        Ok(Self {
            curve,
            correction,
            report: DamageReport::default(),
        })
    }

    /// Damage of one cycle, `count / N(S_ar)` [-].
    #[inline]
    pub fn damage_of(&self, c: &Cycle) -> f64 {
        let s_ar = self.correction.equivalent_amplitude(c.amplitude(), c.mean);
        let life = self.curve.cycles_to_failure_amplitude(s_ar);
        if life == 0.0 || s_ar == f64::INFINITY {
            return f64::INFINITY;
        }
        c.count / life
    }

    /// The damage so far.
    pub fn report(&self) -> DamageReport {
        let mut r = self.report;
        r.residue_share = if r.damage > 0.0 {
            r.residue_damage / r.damage
        } else {
            0.0
        };
        r
    }

    /// The S-N curve.
    pub fn curve(&self) -> &SnCurve {
        &self.curve
    }

    /// The mean-stress correction.
    pub fn correction(&self) -> &MeanStressCorrection {
        &self.correction
    }
}

impl DamageAccumulator {
    /// Adds a cycle whose damage `d` is known.
    #[inline(always)]
    fn add(&mut self, c: &Cycle, d: f64) {
        if d == f64::INFINITY {
            self.report.beyond_static_strength += 1;
        }
        self.report.damage += d;
        self.report.cycles += c.count;
        if c.residue {
            self.report.residue_damage += d;
            self.report.residue_cycles += c.count;
        }
    }

    /// The whole-number slopes of the curve for the batch path: `(k, k₂, NB)` with
    /// `k₂ = 0` for Miner original (no damage below the knee) and `NB` the bit length of
    /// the larger; `None` when a slope is not a whole number below `2^MAX_BITS`.
    fn whole_slopes(&self) -> Option<(u64, u64, u32)> {
        let limit = f64::from(1u32 << crate::powi::MAX_BITS);
        let whole = |k: f64| (k >= 1.0 && k < limit && k == k.floor()).then_some(k as u64);
        let k1 = whole(self.curve.slope)?;
        let k2 = match self.curve.slope_below_knee() {
            Some(k2) => whole(k2)?,
            None => 0,
        };
        Some((k1, k2, u64::BITS - k1.max(k2).leading_zeros()))
    }

    /// [`CycleSink::cycles`] for at most [`BATCH`] cycles: the damage of every cycle
    /// first, by the same operations as [`DamageAccumulator::damage_of`] but with the
    /// branch-free power of [`crate::powi`] (a loop without branches over independent
    /// cycles, which the compiler vectorises), then `damage_of` itself for the cycles where
    /// that power is not certain or the stress is out of the ordinary, then the sums in
    /// counting order. Bit for bit the cycle-by-cycle result.
    #[inline(always)]
    fn batch<const NB: u32, const FMA: bool>(&mut self, batch: &[Cycle], k1: u64, k2: u64) {
        let c = &self.curve;
        let (measure, knee, n_knee) = (c.measure, c.knee_stress, c.knee_cycles);
        // No cut-off: s < 0 is never true for the s > 0 that take the fast path.
        let cutoff = c.cutoff.unwrap_or(0.0);
        let bound = crate::powi::bound(k1.max(k2) as u32);
        let corr = self.correction;
        let n = batch.len().min(BATCH);
        // Structure of arrays: the equivalent stress (in the curve's measure) and the count.
        let mut s = [1.0f64; BATCH];
        let mut s_ar = [1.0f64; BATCH];
        let mut count = [0.0f64; BATCH];
        if corr == MeanStressCorrection::None {
            // (the same operations as `equivalent_amplitude`, without its dispatch)
            for (((c, s), a), n) in batch.iter().zip(&mut s).zip(&mut s_ar).zip(&mut count) {
                *a = c.amplitude();
                *s = measure.from_amplitude(*a);
                *n = c.count;
            }
        } else {
            for (((c, s), a), n) in batch.iter().zip(&mut s).zip(&mut s_ar).zip(&mut count) {
                *a = corr.equivalent_amplitude(c.amplitude(), c.mean);
                *s = measure.from_amplitude(*a);
                *n = c.count;
            }
        }
        let mut d = [0.0f64; BATCH];
        let mut slow = [0u64; BATCH];
        for i in 0..BATCH {
            let (s, a) = (s[i], s_ar[i]);
            let above = s >= knee;
            let k = if above { k1 } else { k2 };
            let (p, certain) = crate::powi::powi_lanes::<NB, FMA>(knee / s, k, bound);
            let v = count[i] / (n_knee * p);
            // No damage: below the cut-off, or below the knee of Miner original
            // (`damage_of` gives count / ∞ = +0).
            let none = (s < cutoff) | (!above & (k2 == 0));
            let ordinary = (s > 0.0) & (s < f64::INFINITY) & (a < f64::INFINITY);
            d[i] = if none { 0.0 } else { v };
            slow[i] = u64::from(!ordinary | (!none & !certain));
        }
        // The uncertain ones, gathered without a branch, then done one by one.
        let mut todo = [0u8; BATCH];
        let mut m = 0;
        for (i, &slow) in slow.iter().enumerate().take(n) {
            todo[m & (BATCH - 1)] = i as u8;
            m += slow as usize;
        }
        for &i in todo.iter().take(m) {
            let i = usize::from(i);
            if let (Some(c), Some(d)) = (batch.get(i), d.get_mut(i)) {
                *d = self.damage_of(c);
            }
        }
        // The sums, in counting order, in registers.
        let mut r = self.report;
        for (c, &d) in batch.iter().zip(&d) {
            r.beyond_static_strength += u64::from(d == f64::INFINITY);
            r.damage += d;
            r.cycles += c.count;
            if c.residue {
                r.residue_damage += d;
                r.residue_cycles += c.count;
            }
        }
        self.report = r;
    }

    /// [`DamageAccumulator::batch`] for the bit length `nb` of the slopes, batch by batch.
    #[inline(always)]
    fn batches_nb<const FMA: bool>(&mut self, all: &[Cycle], k1: u64, k2: u64, nb: u32) {
        for b in all.chunks(BATCH) {
            match nb {
                1 => self.batch::<1, FMA>(b, k1, k2),
                2 => self.batch::<2, FMA>(b, k1, k2),
                3 => self.batch::<3, FMA>(b, k1, k2),
                4 => self.batch::<4, FMA>(b, k1, k2),
                _ => self.batch::<5, FMA>(b, k1, k2),
            }
        }
    }

    /// The batches with AVX2 and FMA (4 cycles per instruction).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn batches_avx2(&mut self, all: &[Cycle], k1: u64, k2: u64, nb: u32) {
        self.batches_nb::<true>(all, k1, k2, nb);
    }

    /// The batches with AVX-512 and FMA (8 cycles per instruction; the same operations, so
    /// the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn batches_avx512(&mut self, all: &[Cycle], k1: u64, k2: u64, nb: u32) {
        self.batches_nb::<true>(all, k1, k2, nb);
    }

    /// The batches on any CPU.
    fn batches(&mut self, all: &[Cycle], k1: u64, k2: u64, nb: u32) {
        self.batches_nb::<false>(all, k1, k2, nb);
    }
}

/// Cycles per batch of [`DamageAccumulator`]'s [`CycleSink::cycles`].
const BATCH: usize = 32;

impl CycleSink for DamageAccumulator {
    #[inline]
    fn cycle(&mut self, c: &Cycle) {
        let d = self.damage_of(c);
        self.add(c, d);
    }

    fn cycles(&mut self, all: &[Cycle]) {
        let Some((k1, k2, nb)) = self.whole_slopes() else {
            for c in all {
                self.cycle(c);
            }
            return;
        };
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above).
            unsafe { self.batches_avx512(all, k1, k2, nb) };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            unsafe { self.batches_avx2(all, k1, k2, nb) };
            return;
        }
        self.batches(all, k1, k2, nb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sn::{BelowKnee, StressMeasure};
    use approx::assert_relative_eq;

    const MPA: f64 = 1e6;

    #[test]
    fn val_miner_block_loading_hand_calculation() {
        // Curve: ΔS_D = 100 MPa at N_D = 2e6, k = 3, Haibach k2 = 5 below.
        // Blocks (range, n):  200 MPa × 1e5 → N = 2.5e5,   D = 0.4
        //                     150 MPa × 1e5 → N = 5.925…e5, D = 0.16875
        //                      50 MPa × 1e6 → N = 6.4e7,   D = 0.015625
        // Σ D = 0.584375 (exact decimal).
        let sn = SnCurve::new(
            StressMeasure::Range,
            100.0 * MPA,
            2e6,
            3.0,
            BelowKnee::Haibach,
        )
        .unwrap();
        let blocks = [(200.0 * MPA, 1e5), (150.0 * MPA, 1e5), (50.0 * MPA, 1e6)];
        let d = miner_sum(
            blocks
                .iter()
                .map(|&(s, n)| (n, sn.cycles_to_failure_range(s))),
        );
        // Tolerance: 1e-12 relative (three powf and a sum).
        assert_relative_eq!(d, 0.584375, max_relative = 1e-12);

        // Same through the accumulator with cycle objects (one record per block, count n is
        // not a rainflow count here but the accumulator only multiplies by it).
        let mut acc = DamageAccumulator::new(sn, MeanStressCorrection::None).unwrap();
        for &(s, n) in &blocks {
            acc.cycle(&Cycle::between(0, 0.0, 1, s, n, false));
        }
        assert_relative_eq!(acc.report().damage, 0.584375, max_relative = 1e-12);
        assert_eq!(acc.report().residue_share, 0.0);
    }

    #[test]
    fn residue_share_and_static_failure() {
        let sn = SnCurve::new(
            StressMeasure::Amplitude,
            50.0 * MPA,
            2e6,
            3.0,
            BelowKnee::Elementary,
        )
        .unwrap();
        let mut acc = DamageAccumulator::new(sn, MeanStressCorrection::None).unwrap();
        acc.cycle(&Cycle::between(0, 0.0, 1, 200.0 * MPA, 1.0, false)); // S_a = 100: N = 2.5e5
        acc.cycle(&Cycle::between(1, 200.0 * MPA, 2, 0.0, 0.5, true)); // half of it
        let r = acc.report();
        assert_relative_eq!(r.damage, 1.5 / 2.5e5, max_relative = 1e-12);
        assert_relative_eq!(r.residue_share, 1.0 / 3.0, max_relative = 1e-12);
        assert_eq!(r.cycles, 1.5);
        assert_eq!(r.residue_cycles, 0.5);

        let g = MeanStressCorrection::Goodman {
            ultimate_strength: 100.0 * MPA,
        };
        let mut acc = DamageAccumulator::new(sn, g).unwrap();
        acc.cycle(&Cycle::between(0, 150.0 * MPA, 1, 160.0 * MPA, 1.0, false));
        assert_eq!(acc.report().damage, f64::INFINITY);
        assert_eq!(acc.report().beyond_static_strength, 1);
        assert!(
            DamageAccumulator::new(sn, MeanStressCorrection::Fkm { sensitivity: 2.0 }).is_err()
        );
    }
}
