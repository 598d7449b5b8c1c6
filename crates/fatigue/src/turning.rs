//! Turning points (reversals): the peaks and valleys of a signal, streaming, with an
//! optional hysteresis gate.
//!
//! # Rules
//!
//! * The **first sample** is always the first reversal (index 0), as in ASTM E1049-85 and the
//!   Python `rainflow` package.
//! * A **plateau** (run of equal samples) is one point; its reversal carries the index of the
//!   **last** sample of the run (the Python `rainflow` convention). The first reversal keeps
//!   index 0 even when the signal starts on a plateau.
//! * The **last extreme** is the last reversal. Without a gate it is the last sample (index of
//!   the last sample, even if the signal ends on a plateau).
//! * **Hysteresis gate** `h ≥ 0`: a pending extreme is confirmed as a reversal only once the
//!   signal has moved back from it by **more than** `h`; every range between consecutive
//!   reversals except the last is therefore `> h` (ranges `≤ h` are filtered out). At the end
//!   of the signal the pending extreme is emitted, and a final retreat `≤ h` is dropped. The
//!   first direction is set by the first sample that differs from the first sample by more
//!   than `h`. With `h = 0` this is plain reversal detection.
//! * A **constant** signal has one reversal (its first sample) and therefore no cycle; an
//!   empty signal has none. Neither is an error. NaN or infinite samples are an error.
//!
//! The hot loop works block by block (1024 samples) and writes the reversals to a fixed
//! scratch buffer (allocated once per detector), handed on after each block. Without a gate
//! a block is first scanned for sign changes of the increments (on x86-64 with SSE2, two at
//! a time, into one bit mask per 64 samples, while the next block is prefetched); a block
//! with a plateau is done again by a loop that merges it. No loop branches on whether a
//! given sample is a reversal (the read-off of a bit mask branches once per 64 samples).

use std::hint::select_unpredictable;

use serde::{Deserialize, Serialize};

use crate::error::{RainflowError, first_non_finite, non_negative_finite};

/// A reversal (turning point): a peak or a valley of the signal, or its first / last point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reversal {
    /// Global sample index in the original signal (see the module rules for plateaus).
    pub index: usize,
    /// Signal value at the reversal [signal unit].
    pub value: f64,
}

/// Samples per block of the hot loop (a power of two; the scratch buffer holds one block's
/// reversals).
pub(crate) const BLOCK: usize = 1024;

/// Receiver of reversals inside the crate (a trait rather than a closure so that the
/// counting code is inlined into the detector's loop).
pub(crate) trait ReversalSink {
    /// One reversal.
    fn reversal(&mut self, r: Reversal);
    /// The reversals of one block, in order.
    #[inline(always)]
    fn block(&mut self, rs: &[Reversal]) {
        for &r in rs {
            self.reversal(r);
        }
    }
}

/// Adapts a closure into a [`ReversalSink`].
pub(crate) struct Emit<F>(pub F);

impl<F: FnMut(Reversal)> ReversalSink for Emit<F> {
    #[inline(always)]
    fn reversal(&mut self, r: Reversal) {
        (self.0)(r);
    }
}

/// Streaming reversal detector state (shared by [`TurningPoints`] and [`crate::Rainflow`]).
#[derive(Debug, Clone)]
pub(crate) struct Tracker {
    /// Hysteresis gate h ≥ 0 [signal unit].
    h: f64,
    /// Whether the first sample has been seen (and emitted).
    started: bool,
    /// Value of the first sample (used until a direction is known).
    first: f64,
    /// The pending extreme (meaningful once `dir != 0`).
    cand: Reversal,
    /// +1 while rising, −1 while falling, 0 while undetermined.
    dir: f64,
    /// Global index of the next sample.
    next: usize,
    /// The last sample seen (the sample before the next block) [signal unit].
    last: f64,
}

impl Tracker {
    pub(crate) fn new(h: f64) -> Self {
        Self {
            h,
            started: false,
            first: 0.0,
            cand: Reversal {
                index: 0,
                value: 0.0,
            },
            dir: 0.0,
            next: 0,
            last: 0.0,
        }
    }

    /// Number of samples seen so far.
    #[inline]
    pub(crate) fn samples(&self) -> usize {
        self.next
    }

    /// One sample (`index`, `x`), the general (slow) path; `x` must be finite.
    #[inline]
    pub(crate) fn step<R: ReversalSink + ?Sized>(&mut self, index: usize, x: f64, out: &mut R) {
        self.last = x;
        if !self.started {
            self.started = true;
            self.first = x;
            out.reversal(Reversal { index, value: x });
        } else if self.dir == 0.0 {
            let d = x - self.first;
            if d.abs() > self.h {
                self.dir = if d > 0.0 { 1.0 } else { -1.0 };
                self.cand = Reversal { index, value: x };
            }
        } else {
            let d = (x - self.cand.value) * self.dir;
            if d >= 0.0 {
                self.cand = Reversal { index, value: x };
            } else if -d > self.h {
                out.reversal(self.cand);
                self.dir = -self.dir;
                self.cand = Reversal { index, value: x };
            }
        }
    }

    /// Feeds a chunk of finite samples (checked by the caller), numbering them from
    /// `self.next`, using `buf` as scratch space.
    #[inline(always)]
    pub(crate) fn run<R: ReversalSink + ?Sized>(
        &mut self,
        chunk: &[f64],
        buf: &mut Scratch,
        out: &mut R,
    ) {
        let base = self.next;
        let mut i = 0;
        // Prologue: until a direction is established (a handful of samples).
        while i < chunk.len() && self.dir == 0.0 {
            self.step(base + i, chunk[i], out);
            i += 1;
        }
        let rest = match chunk.get(i..) {
            Some(rest) if self.dir != 0.0 && !rest.is_empty() => rest,
            _ => {
                self.next = base + chunk.len();
                return;
            }
        };
        // Hot loop, in blocks of at most BLOCK samples. `dir` is ±1, so
        // `d = (x − cand) · dir` is exact: d ≥ 0 means the signal goes on in the current
        // direction (or stays level: a plateau, whose index moves to the latest sample);
        // d < −h means it has turned back by more than the gate and the pending extreme is a
        // reversal. The loop has no data-dependent branch (a random signal would mispredict
        // half of them): the pending extreme is written to the scratch buffer at every sample
        // and the write position advances only at a reversal. The reversals of a block are
        // handed on after the block.
        let h = self.h;
        let mut cand = self.cand;
        // Sign flips and selections act on the bit patterns: integer conditional moves
        // (x86 has no floating-point cmov, and a float select would become a branch).
        const SIGN: u64 = 1 << 63;
        let mut dir_bits = self.dir.to_bits();
        let mut start = base + i;
        // The sample before the current block (after the prologue, `step` has set `last`).
        let mut prev_value = self.last;
        for block in rest.chunks(BLOCK) {
            let mut n = 0usize;
            // No gate: first try the scan for a block without plateau (the common case for
            // measured or simulated data), which gives up when it meets a zero increment;
            // the block is then done by the plateau-aware loop below.
            let fast = if h == 0.0 {
                scan_without_plateau(block, start, cand, dir_bits, &mut buf.0)
            } else {
                None
            };
            if let Some((m, last_inc)) = fast {
                n = m;
                dir_bits = last_inc;
                if let Some(&value) = block.last() {
                    cand = Reversal {
                        index: start + block.len() - 1,
                        value,
                    };
                }
            } else if h == 0.0 {
                // No gate: the pending extreme is always the previous sample, and the current
                // direction is the sign of the last non-zero increment. Carrying only that
                // sign (one conditional move per sample) keeps the loop-carried dependency
                // short: the signal turns when a non-zero increment has the other sign.
                for (k, &x) in block.iter().enumerate() {
                    let inc = (x - cand.value).to_bits();
                    let nonzero = (inc << 1) != 0; // neither +0 nor −0
                    let turned = nonzero & ((inc ^ dir_bits) & SIGN != 0);
                    buf.0[n & (BLOCK - 1)] = cand;
                    n += usize::from(turned);
                    dir_bits = select_unpredictable(nonzero, inc, dir_bits);
                    cand = Reversal {
                        index: start + k,
                        value: x,
                    };
                }
            } else if let Some((m, _)) = scan_without_plateau(
                block,
                start,
                Reversal {
                    index: start.wrapping_sub(1),
                    value: prev_value,
                },
                // Only decides whether the sample before the block is flagged: it has been
                // fed already, and feeding it again changes nothing (d = 0 takes it again).
                0,
                &mut buf.1,
            ) {
                // Gate, block without plateau: the gated detector fed with the block's
                // ungated turning points and its last sample only. Between two of them the
                // signal is monotone, and on a monotone run the gated rule ends in the same
                // state (pending extreme, direction, reversals emitted) whether it sees every
                // sample or only the run's end: going on, each sample is taken and the last
                // one stays; turning back, the run's end has retreated at least as far as
                // any sample before it, so it turns iff one of them did, and after a turn the
                // rest of the run goes on in the new direction up to the end.
                let last = Reversal {
                    index: start + block.len() - 1,
                    value: block.last().copied().unwrap_or(prev_value),
                };
                let points = buf
                    .1
                    .get(..m)
                    .unwrap_or(&[])
                    .iter()
                    .chain(std::iter::once(&last));
                for r in points {
                    let d = (r.value - cand.value) * f64::from_bits(dir_bits);
                    let turned = d < -h;
                    if turned {
                        if let Some(slot) = buf.0.get_mut(n) {
                            *slot = cand;
                        }
                        n += 1;
                        dir_bits ^= SIGN;
                    }
                    if turned | (d >= 0.0) {
                        cand = *r;
                    }
                }
            } else {
                for (k, &x) in block.iter().enumerate() {
                    let d = (x - cand.value) * f64::from_bits(dir_bits);
                    let turned = d < -h;
                    buf.0[n & (BLOCK - 1)] = cand;
                    n += usize::from(turned);
                    dir_bits ^= select_unpredictable(turned, SIGN, 0);
                    // x becomes the pending extreme when it goes further (or level), and
                    // after a turn.
                    let take = turned | (d >= 0.0);
                    cand = Reversal {
                        index: select_unpredictable(take, start + k, cand.index),
                        value: f64::from_bits(select_unpredictable(
                            take,
                            x.to_bits(),
                            cand.value.to_bits(),
                        )),
                    };
                }
            }
            // n ≤ block length ≤ BLOCK: every reversal of the block is in the buffer.
            out.block(buf.0.get(..n).unwrap_or(&[]));
            start += block.len();
            prev_value = block.last().copied().unwrap_or(prev_value);
        }
        self.cand = cand;
        self.last = prev_value;
        // Only the sign of `dir_bits` is meaningful (the h = 0 loop stores an increment).
        self.dir = if dir_bits & SIGN != 0 { -1.0 } else { 1.0 };
        self.next = base + chunk.len();
    }

    /// Emits the pending extreme (end of signal).
    #[inline]
    pub(crate) fn finish<R: ReversalSink + ?Sized>(&mut self, out: &mut R) {
        if self.dir != 0.0 {
            out.reversal(self.cand);
            self.dir = 0.0;
        }
    }
}

/// Reversal detection without gate in a block that has no plateau: sample k − 1 is a
/// reversal exactly when the increments before and after it have opposite signs. `prev` is
/// the sample before the block (the pending extreme; with h = 0 always the previous sample),
/// `prev_inc` the bits of the increment that led to it (only the sign is used), and `start`
/// the global index of `block[0]`. Writes the reversals to `out` and returns their number and
/// the bits of the last increment, or `None` (and garbage in `out`) if an increment is zero
/// (±0: a plateau).
#[inline(always)]
fn scan_without_plateau(
    block: &[f64],
    start: usize,
    prev: Reversal,
    prev_inc: u64,
    out: &mut [Reversal; BLOCK],
) -> Option<(usize, u64)> {
    // SIMD for the whole groups of 64 samples where available; the rest (and everything on
    // other targets) one sample at a time, with the same rule.
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    // SAFETY: `scan_groups` is safe code that only needs SSE2, which this cfg guarantees
    // (it is part of the x86-64 baseline). It buys about 2x on the scan (the only cost of a
    // signal with few reversals), mostly through the prefetch, which needs the intrinsic.
    let (mut n, mut prev, mut prev_inc, done) =
        unsafe { scan_groups(block, start, prev, prev_inc, out) }?;
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    let (mut n, mut prev, mut prev_inc, done) = (0, prev, prev_inc, 0);
    let tail = block.get(done..).unwrap_or(&[]);
    let mut flat = false;
    for (k, &x) in tail.iter().enumerate() {
        let inc = (x - prev.value).to_bits();
        flat |= (inc << 1) == 0; // +0 or −0
        out[n & (BLOCK - 1)] = prev;
        n += ((inc ^ prev_inc) >> 63) as usize;
        prev_inc = inc;
        prev = Reversal {
            index: start + done + k,
            value: x,
        };
    }
    (!flat).then_some((n, prev_inc))
}

/// Samples per group of [`scan_groups`] (the bits of one `u64`).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
const GROUP: usize = 64;

/// The whole groups of 64 samples of [`scan_without_plateau`], with SSE2: two increments at
/// a time, their sign bits collected into one `u64` per group; a set bit of
/// `signs ^ (signs << 1)` marks a change of sign, whose reversals are then read off bit by
/// bit. The next block is prefetched meanwhile. Returns the reversals written, the last
/// sample and increment, and the number of samples done, or `None` if an increment is zero.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[target_feature(enable = "sse2")]
#[inline]
fn scan_groups(
    block: &[f64],
    start: usize,
    first: Reversal,
    first_inc: u64,
    out: &mut [Reversal; BLOCK],
) -> Option<(usize, Reversal, u64, usize)> {
    use std::arch::x86_64::{
        _MM_HINT_T0, _mm_cmpeq_pd, _mm_movemask_pd, _mm_or_pd, _mm_prefetch, _mm_set_pd,
        _mm_set1_pd, _mm_setzero_pd, _mm_shuffle_pd, _mm_sub_pd,
    };
    const MAX_GROUPS: usize = BLOCK / GROUP;
    let mut signs = [0u64; MAX_GROUPS];
    let groups = block.chunks_exact(GROUP);
    let done = block.len() - groups.remainder().len();
    // Pass 1: sign bits of the increments, and whether one of them is zero.
    let zero = _mm_setzero_pd();
    let mut flat = zero;
    let mut before = _mm_set1_pd(first.value);
    for (g, group) in signs.iter_mut().zip(groups) {
        // Ask for the same group of the next block now, so that it arrives from memory while
        // this block is counted (a long signal is not in the cache: it was just read by the
        // finiteness check).
        for line in 0..GROUP / 8 {
            let ahead = group.as_ptr().wrapping_add(BLOCK + 8 * line).cast::<i8>();
            // A prefetch is only a hint to the cache: it never faults, whatever the address
            // (computed with `wrapping_add`, defined for any offset; never dereferenced).
            _mm_prefetch::<_MM_HINT_T0>(ahead);
        }
        let mut m = 0u64;
        for (j, pair) in group.chunks_exact(2).enumerate() {
            if let [x0, x1] = *pair {
                let cur = _mm_set_pd(x1, x0);
                // (sample before x0, x0)
                let prev = _mm_shuffle_pd::<1>(before, cur);
                let inc = _mm_sub_pd(cur, prev);
                flat = _mm_or_pd(flat, _mm_cmpeq_pd(inc, zero));
                m |= (_mm_movemask_pd(inc) as u64) << (2 * j);
                before = cur;
            }
        }
        *g = m;
    }
    if _mm_movemask_pd(flat) != 0 {
        return None;
    }
    // Pass 2: the reversals. Bit j of group g marks a sign change at sample 64 g + j, so the
    // sample before it is a reversal (the pending extreme `first` for the first sample).
    let mut n = 0usize;
    let mut carry = first_inc >> 63;
    for (g, &m) in signs.iter().enumerate().take(done / GROUP) {
        let mut turns = m ^ ((m << 1) | carry);
        carry = m >> 63;
        while turns != 0 {
            let j = GROUP * g + turns.trailing_zeros() as usize;
            let k = j.wrapping_sub(1);
            out[n & (BLOCK - 1)] = block.get(k).map_or(first, |&value| Reversal {
                index: start + k,
                value,
            });
            n += 1;
            turns &= turns - 1;
        }
    }
    let last = match done.checked_sub(1).and_then(|k| block.get(k)) {
        Some(&value) => Reversal {
            index: start + done - 1,
            value,
        },
        None => first,
    };
    // Only the sign of the increment is used downstream.
    Some((n, last, carry << 63, done))
}

/// Scratch buffer for [`Tracker::run`]: the reversals of one block.
#[derive(Debug, Clone)]
pub(crate) struct Scratch(Box<[Reversal; BLOCK]>, Box<[Reversal; BLOCK]>);

/// A new scratch buffer (allocated once per counter).
pub(crate) fn scratch() -> Scratch {
    let block = || {
        Box::new(
            [Reversal {
                index: 0,
                value: 0.0,
            }; BLOCK],
        )
    };
    Scratch(block(), block())
}

/// Streaming reversal detection: push chunks, receive reversals through a closure.
///
/// ```
/// use fatigue::TurningPoints;
/// let mut tp = TurningPoints::new();
/// let mut out = Vec::new();
/// tp.push(&[0.0, 1.0, 2.0], |r| out.push(r.value))?;
/// tp.push(&[1.0, 1.0, 3.0], |r| out.push(r.value))?;
/// tp.finish(|r| out.push(r.value));
/// assert_eq!(out, vec![0.0, 2.0, 1.0, 3.0]);
/// # Ok::<(), fatigue::RainflowError>(())
/// ```
#[derive(Debug, Clone)]
pub struct TurningPoints {
    tracker: Tracker,
    reversals: u64,
    buf: Scratch,
}

impl Default for TurningPoints {
    fn default() -> Self {
        Self::new()
    }
}

impl TurningPoints {
    /// A detector without hysteresis gate (h = 0).
    pub fn new() -> Self {
        Self {
            tracker: Tracker::new(0.0),
            reversals: 0,
            buf: scratch(),
        }
    }

    /// A detector with hysteresis gate `h` [signal unit]: reversal ranges `≤ h` are filtered
    /// out. Error (key `hysteresis`) unless `h` is finite and `≥ 0`.
    pub fn with_hysteresis(h: f64) -> Result<Self, RainflowError> {
        let h = non_negative_finite("hysteresis", h)?;
        Ok(Self {
            tracker: Tracker::new(h),
            reversals: 0,
            buf: scratch(),
        })
    }

    /// Feeds the next chunk of samples; confirmed reversals are passed to `out` in order.
    /// A chunk containing NaN or ±inf is rejected as a whole (nothing of it is consumed).
    pub fn push<F: FnMut(Reversal)>(
        &mut self,
        chunk: &[f64],
        mut out: F,
    ) -> Result<(), RainflowError> {
        if let Some(i) = first_non_finite(chunk) {
            return Err(RainflowError::NonFinite {
                index: self.tracker.samples() + i,
                value: chunk[i],
            });
        }
        let n = &mut self.reversals;
        self.tracker.run(
            chunk,
            &mut self.buf,
            &mut Emit(|r| {
                *n += 1;
                out(r);
            }),
        );
        Ok(())
    }

    /// Ends the signal: emits the last pending extreme and returns the total number of
    /// reversals emitted.
    pub fn finish<F: FnMut(Reversal)>(mut self, mut out: F) -> u64 {
        let n = &mut self.reversals;
        self.tracker.finish(&mut Emit(|r| {
            *n += 1;
            out(r);
        }));
        self.reversals
    }

    /// Number of samples pushed so far.
    pub fn samples(&self) -> usize {
        self.tracker.samples()
    }
}

/// All reversals of a whole signal with hysteresis gate `h` (0 for none).
pub fn reversals(signal: &[f64], h: f64) -> Result<Vec<Reversal>, RainflowError> {
    let mut tp = TurningPoints::with_hysteresis(h)?;
    let mut out = Vec::new();
    tp.push(signal, |r| out.push(r))?;
    tp.finish(|r| out.push(r));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(x: &[f64], h: f64) -> Vec<(usize, f64)> {
        reversals(x, h)
            .unwrap()
            .into_iter()
            .map(|r| (r.index, r.value))
            .collect()
    }

    #[test]
    fn plateaus_take_the_last_index_except_at_the_start() {
        // Hand-worked from the module rules.
        assert_eq!(
            pairs(&[0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0], 0.0),
            vec![(0, 0.0), (4, 1.0), (6, 0.0)]
        );
        assert_eq!(
            pairs(&[1.0, 0.0, 0.0, 1.0], 0.0),
            vec![(0, 1.0), (2, 0.0), (3, 1.0)]
        );
        // Monotone: first and last only.
        assert_eq!(pairs(&[0.0, 1.0, 2.0], 0.0), vec![(0, 0.0), (2, 2.0)]);
    }

    #[test]
    fn empty_and_constant_give_no_ranges() {
        assert!(pairs(&[], 0.0).is_empty());
        assert_eq!(pairs(&[2.0; 5], 0.0), vec![(0, 2.0)]);
        assert_eq!(pairs(&[2.0], 0.0), vec![(0, 2.0)]);
        assert_eq!(pairs(&[0.0, 1.0], 0.0), vec![(0, 0.0), (1, 1.0)]);
    }

    #[test]
    fn hysteresis_gate_filters_small_ranges() {
        // Ranges: 0→5 (5), 5→4.5 (0.5, filtered), 4.5→6 ..., 6→1 (5), 1→1.8 (0.8, final retreat dropped).
        let x = [0.0, 5.0, 4.5, 6.0, 1.0, 1.8];
        assert_eq!(pairs(&x, 1.0), vec![(0, 0.0), (3, 6.0), (4, 1.0)]);
        // A range exactly equal to the gate is filtered (strict inequality).
        assert_eq!(pairs(&[0.0, 1.0, 0.0, 3.0], 1.0), vec![(0, 0.0), (3, 3.0)]);
        assert_eq!(pairs(&x, 0.0).len(), 6);
    }

    #[test]
    fn regress_empty_chunks_before_the_first_move() {
        // Regression: empty and level chunks before the first move must not set a direction.
        let mut tp = TurningPoints::new();
        let mut out = Vec::new();
        for chunk in [&[1.0][..], &[], &[1.0, 1.0], &[], &[0.0], &[], &[2.0]] {
            tp.push(chunk, |r| out.push((r.index, r.value))).unwrap();
        }
        tp.finish(|r| out.push((r.index, r.value)));
        assert_eq!(out, vec![(0, 1.0), (3, 0.0), (4, 2.0)]);
    }

    #[test]
    fn non_finite_is_an_error_with_global_index() {
        let mut tp = TurningPoints::new();
        tp.push(&[0.0, 1.0, 2.0], |_| {}).unwrap();
        let e = tp.push(&[1.0, f64::NAN], |_| {}).unwrap_err();
        assert!(matches!(e, RainflowError::NonFinite { index: 4, .. }));
        // The rejected chunk was not consumed.
        assert_eq!(tp.samples(), 3);
        assert!(TurningPoints::with_hysteresis(-1.0).is_err());
        assert!(TurningPoints::with_hysteresis(f64::NAN).is_err());
    }
}
