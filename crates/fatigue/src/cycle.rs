//! The counted [`Cycle`] and the [`CycleSink`] recorder trait.
//!
//! The detector ([`crate::Rainflow`]) finds cycles; a sink receives them one at a time.
//! A sink decides what to keep: all cycles ([`Vec<Cycle>`]), only sums ([`CycleCounter`],
//! [`crate::PseudoDamage`], [`crate::DamageAccumulator`]), or a binned matrix
//! ([`crate::RangeMeanMatrix`], [`crate::FromToMatrix`]). Several sinks are fed at once with a
//! tuple `(a, b)` or `(a, (b, c))`.

use serde::{Deserialize, Serialize};

/// One rainflow cycle (count 1.0) or half cycle (count 0.5).
///
/// Stress measure: `range` is the full range ΔS = max − min, **not** the amplitude; the
/// amplitude is S_a = ΔS / 2 ([`Cycle::amplitude`]). All values are in the unit of the
/// counted signal (Pa for a stress history).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    /// Range ΔS = |to − from| = max − min [signal unit] (full range; amplitude = range / 2).
    pub range: f64,
    /// Mean S_m = (from + to) / 2 [signal unit].
    pub mean: f64,
    /// 1.0 for a full cycle, 0.5 for a half cycle \[cycles\].
    pub count: f64,
    /// Sample index of the reversal where the cycle starts, in the original signal
    /// (global across chunks, counted from the first sample of the first chunk).
    pub start: usize,
    /// Sample index of the reversal where the cycle ends (global, like `start`). For the
    /// cycles closed by [`crate::ResidueRule::Repeated`] the two reversals may come in
    /// either order (`end < start` when the loop closes across the repetition).
    pub end: usize,
    /// Signal value at `start` [signal unit].
    pub from: f64,
    /// Signal value at `end` [signal unit].
    pub to: f64,
    /// `true` when the cycle comes from the residue: the half cycles of the residue (rule
    /// [`crate::ResidueRule::HalfCycles`], including the half cycles that ASTM's three-point
    /// method counts while streaming when a range contains the starting point) and the full
    /// cycles closed by [`crate::ResidueRule::Repeated`].
    pub residue: bool,
}

impl Cycle {
    /// A cycle between the reversals `(start, from)` and `(end, to)`.
    ///
    /// The range is computed as `|from − to|` and the mean as `0.5 · (from + to)`, the same
    /// floating-point operations as the Python `rainflow` package, so results agree bit for
    /// bit.
    #[inline]
    pub fn between(
        start: usize,
        from: f64,
        end: usize,
        to: f64,
        count: f64,
        residue: bool,
    ) -> Self {
        Self {
            range: (from - to).abs(),
            mean: 0.5 * (from + to),
            count,
            start,
            end,
            from,
            to,
            residue,
        }
    }

    /// Amplitude S_a = ΔS / 2 [signal unit].
    #[inline]
    pub fn amplitude(&self) -> f64 {
        0.5 * self.range
    }

    /// Minimum S_min = min(from, to) [signal unit].
    #[inline]
    pub fn min(&self) -> f64 {
        self.from.min(self.to)
    }

    /// Maximum S_max = max(from, to) [signal unit].
    #[inline]
    pub fn max(&self) -> f64 {
        self.from.max(self.to)
    }

    /// Stress ratio R = S_min / S_max [-] (±inf or NaN when S_max = 0).
    #[inline]
    pub fn ratio(&self) -> f64 {
        self.min() / self.max()
    }

    /// `true` for a full cycle (count 1.0).
    #[inline]
    pub fn is_full(&self) -> bool {
        self.count == 1.0
    }
}

/// A recorder of cycles: the counting algorithms call [`CycleSink::cycle`] once per cycle,
/// in counting order.
pub trait CycleSink {
    /// Receives one counted cycle.
    fn cycle(&mut self, c: &Cycle);

    /// Receives several cycles, in counting order; the same as calling [`CycleSink::cycle`]
    /// for each (the default). The three-point counter hands its cycles over in batches so
    /// that a sink can work on several at once (e.g. [`crate::DamageAccumulator`]).
    #[inline]
    fn cycles(&mut self, batch: &[Cycle]) {
        for c in batch {
            self.cycle(c);
        }
    }
}

impl CycleSink for Vec<Cycle> {
    #[inline]
    fn cycle(&mut self, c: &Cycle) {
        self.push(*c);
    }

    #[inline]
    fn cycles(&mut self, batch: &[Cycle]) {
        self.extend_from_slice(batch);
    }
}

impl<S: CycleSink + ?Sized> CycleSink for &mut S {
    #[inline]
    fn cycle(&mut self, c: &Cycle) {
        (**self).cycle(c);
    }

    #[inline]
    fn cycles(&mut self, batch: &[Cycle]) {
        (**self).cycles(batch);
    }
}

impl<A: CycleSink, B: CycleSink> CycleSink for (A, B) {
    #[inline]
    fn cycle(&mut self, c: &Cycle) {
        self.0.cycle(c);
        self.1.cycle(c);
    }

    #[inline]
    fn cycles(&mut self, batch: &[Cycle]) {
        self.0.cycles(batch);
        self.1.cycles(batch);
    }
}

/// Adapts a closure `FnMut(&Cycle)` into a sink.
pub struct FnSink<F>(pub F);

impl<F: FnMut(&Cycle)> CycleSink for FnSink<F> {
    #[inline]
    fn cycle(&mut self, c: &Cycle) {
        (self.0)(c);
    }
}

/// A sink that ignores every cycle (useful when only the [`crate::Summary`] is wanted).
#[derive(Debug, Clone, Copy, Default)]
pub struct NullSink;

impl CycleSink for NullSink {
    #[inline]
    fn cycle(&mut self, _c: &Cycle) {}
}

/// Counts cycles without storing them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CycleCounter {
    /// Number of cycle records received (full and half) [-].
    pub records: u64,
    /// Sum of counts Σ n \[cycles\].
    pub count: f64,
    /// Sum of counts of the residue cycles \[cycles\].
    pub residue_count: f64,
    /// Largest range received ΔS_max [signal unit] (full range; 0 when empty).
    pub max_range: f64,
}

impl CycleSink for CycleCounter {
    #[inline]
    fn cycle(&mut self, c: &Cycle) {
        self.records += 1;
        self.count += c.count;
        if c.residue {
            self.residue_count += c.count;
        }
        // Ranges are never NaN (finite input), so a plain comparison will do (maxsd).
        self.max_range = if c.range > self.max_range {
            c.range
        } else {
            self.max_range
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_derived_quantities() {
        let c = Cycle::between(3, -1.0, 7, 3.0, 1.0, false);
        assert_eq!(c.range, 4.0);
        assert_eq!(c.mean, 1.0);
        assert_eq!(c.amplitude(), 2.0);
        assert_eq!((c.min(), c.max()), (-1.0, 3.0));
        assert_eq!(c.ratio(), -1.0 / 3.0);
        assert!(c.is_full());
    }

    #[test]
    fn tuple_sinks_fan_out() {
        let c = Cycle::between(0, 0.0, 1, 2.0, 0.5, true);
        let mut sink = (Vec::new(), (CycleCounter::default(), NullSink));
        sink.cycle(&c);
        sink.cycle(&c);
        assert_eq!(sink.0.len(), 2);
        assert_eq!(sink.1.0.records, 2);
        assert_eq!(sink.1.0.count, 1.0);
        assert_eq!(sink.1.0.residue_count, 1.0);
        assert_eq!(sink.1.0.max_range, 2.0);
        let mut n = 0;
        FnSink(|_: &Cycle| n += 1).cycle(&c);
        assert_eq!(n, 1);
    }
}
