//! Streaming rainflow counting: ASTM E1049-85 three-point and the four-point method.
//!
//! [`Rainflow`] is the *detector*: one pass over the samples finds the reversals
//! ([`crate::turning`]; block by block of 1024 samples) and feeds the reversals of each
//! block to a stack-based range check, which collects the closed cycles in a small buffer
//! and hands them to a [`CycleSink`], in counting order, after the block (or when 256 are
//! pending). The residue is carried from chunk to chunk, so counting a signal in chunks gives
//! exactly the cycles (values, indices and order) of counting it whole. Memory is the
//! residue stack (a few dozen reversals for typical signals) and fixed scratch buffers
//! allocated once; nothing is allocated per sample.
//!
//! **Speed.** Each [`Rainflow::push`] first checks the whole chunk for NaN/±inf (so that a bad
//! chunk is rejected as a whole), which reads the chunk twice: chunks that fit in the cache
//! (say 16 k – 64 k samples) are the fastest. See `benches/rainflow.rs`.
//!
//! # Three-point method (ASTM E1049-85 §5.4.4)
//!
//! With X the most recent range and Y the previous one (from the three most recent
//! reversals not yet discarded): if X < Y read on; if X ≥ Y and Y contains the starting
//! point, count Y as a half cycle and discard its first point; otherwise count Y as one
//! cycle and discard both of its points. At the end, each remaining range is a half cycle.
//! This is exactly the algorithm of the Python `rainflow` package (3.2.0), whose output
//! (range, mean, count, start index, end index, and order) this crate reproduces.
//!
//! # Four-point method
//!
//! With the last four reversals s0 s1 s2 s3, the inner range |s2 − s1| closes a cycle when
//! it is ≤ both |s1 − s0| and |s3 − s2| (Amzallag et al. 1994; ISO 12110-2; fatpack). Nothing
//! is counted while streaming except closed cycles; the residue is handled at the end by the
//! [`ResidueRule`].
//!
//! # Three-point versus four-point
//!
//! Both methods close the same full cycles (McInnes & Meehan, Int. J. Fatigue 30 (2008)
//! 547–559, "Equivalence of four-point and three-point rainflow cycle counting
//! algorithms"), with one exception: an exact tie. When a range that contains the starting
//! point is followed by an equal range (…, a, b, a, c with |c − a| ≥ |b − a|), ASTM step 5
//! counts a → b as a half cycle and later b → a as another half cycle, where the four-point
//! method closes b → a as one full cycle. Range and mean are the same, only the form
//! differs (two half cycles instead of one full cycle, and other indices).
//!
//! * With [`ResidueRule::HalfCycles`] the two methods therefore give the same range–mean
//!   spectrum (Σ count per range and mean), and identical full cycles when there is no tie.
//!   The three-point method counts the rising part of the residue as half cycles while
//!   streaming (ASTM step 5), the four-point method keeps the whole residue to the end.
//! * With [`ResidueRule::Repeated`] and [`ResidueRule::Discard`] the three-point method does
//!   not count the half cycles of step 5 but keeps those points, and at the end closes
//!   what the four-point check can close in the kept residue (the tie cycles above). Its
//!   residue is then exactly the four-point residue and both methods give the same
//!   spectrum.
//!
//! The crate's tests check all of this against each other and against slow reference
//! implementations ([`crate::reference`]).

use std::hint::select_unpredictable;

use serde::{Deserialize, Serialize};

use crate::cycle::{Cycle, CycleSink};
use crate::error::{RainflowError, first_non_finite, non_negative_finite};
use crate::residue::{ResidueRule, close_repeated, four_point_close};
use crate::turning::{Reversal, ReversalSink, Scratch, Tracker, scratch};

/// Counting method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// ASTM E1049-85 §5.4.4 three-point rainflow (the default; Python `rainflow` compatible).
    #[default]
    ThreePoint,
    /// Four-point rainflow (ISO 12110-2, Amzallag et al. 1994, fatpack).
    FourPoint,
}

/// Counting options.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RainflowOptions {
    /// Counting method.
    pub method: Method,
    /// Residue treatment.
    pub residue: ResidueRule,
    /// Hysteresis gate h [signal unit], `≥ 0`: reversal ranges `≤ h` are filtered out before
    /// counting (0 = no gate). See [`crate::turning`].
    pub hysteresis: f64,
}

impl RainflowOptions {
    /// Checks the options (key `hysteresis`).
    pub fn validate(&self) -> Result<(), RainflowError> {
        non_negative_finite("hysteresis", self.hysteresis)?;
        Ok(())
    }
}

/// What a counting run saw, returned by [`Rainflow::finish`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Samples counted [-].
    pub samples: u64,
    /// Reversals detected, including the first and the last point [-].
    pub reversals: u64,
    /// Full-cycle records emitted (count 1.0), including residue cycles closed by
    /// [`ResidueRule::Repeated`] [-].
    pub full_cycles: u64,
    /// Half-cycle records emitted (count 0.5) [-].
    pub half_cycles: u64,
    /// Σ count over all emitted cycles \[cycles\]. With [`ResidueRule::HalfCycles`],
    /// `2 · count = reversals − 1` (every range between consecutive reversals is counted once
    /// as half of a cycle).
    pub count: f64,
    /// Reversals in the residue when the signal ended (for the three-point method with
    /// [`ResidueRule::HalfCycles`], those still on the stack) [-].
    pub residue_reversals: u64,
    /// Σ count over the cycles flagged `residue` \[cycles\].
    pub residue_count: f64,
}

/// A cycle closed by the three-point method, kept until the cycles of the block are handed
/// to the sink: from `a` to `b`, a half cycle (residue, step 5) or a full cycle.
#[derive(Debug, Clone, Copy)]
struct Closed {
    a: Reversal,
    b: Reversal,
    half: bool,
}

/// The range `|u − v|` as the bit pattern of the (non-negative) float. For non-negative
/// floats other than NaN the bit patterns, read as integers, are ordered like the values,
/// so ranges are compared exactly as integers (NaN cannot occur: samples are finite, and a
/// difference of finite values is at worst infinite). Integers keep the loop-carried state
/// of the counting loop in general-purpose registers and selects branch-free.
#[inline(always)]
fn range_bits(u: f64, v: f64) -> u64 {
    (u - v).to_bits() & !(1 << 63)
}

/// `if c { a } else { b }` for floats, as an integer select (a conditional move: x86 has
/// none for floats, and a branch on a random condition would be mispredicted).
#[inline(always)]
fn select_value(c: bool, a: f64, b: f64) -> f64 {
    f64::from_bits(select_unpredictable(c, a.to_bits(), b.to_bits()))
}

/// The values of the four top reversals of the three-point stack, `… w z a b` (b on top;
/// 0 where the stack is shallower), and the range `y = |b − a|` ([`range_bits`]).
#[derive(Debug, Clone, Copy)]
struct Top {
    w: f64,
    z: f64,
    a: f64,
    b: f64,
    y: u64,
}

impl Top {
    /// Reads them from `st[..len]`.
    #[inline(always)]
    fn load(st: &[Reversal], len: usize) -> Self {
        let v = |d: usize| st.get(len.wrapping_sub(d)).map_or(0.0, |r| r.value);
        let (w, z, a, b) = (v(4), v(3), v(2), v(1));
        Self {
            w,
            z,
            a,
            b,
            y: range_bits(b, a),
        }
    }
}

/// Capacity of the buffer of closed cycles (a power of two).
const CLOSED: usize = 256;

/// Cycles handed to the sink at a time ([`CycleSink::cycles`]).
const BATCH: usize = 32;

/// A placeholder reversal (unused stack slots).
const NOWHERE: Reversal = Reversal {
    index: 0,
    value: 0.0,
};

/// Counting state kept apart from the reversal tracker so that both can be borrowed at once.
#[derive(Debug, Clone)]
struct Counter {
    method: Method,
    rule: ResidueRule,
    /// Reversals not yet closed (for the three-point method: ranges strictly decreasing).
    /// Three-point method: only `stack[..depth]` is live; the slots above are scratch space
    /// (at least one per reversal of the block being counted), so that the hot loop writes
    /// without growing the vector.
    stack: Vec<Reversal>,
    /// Three-point method: number of live reversals in `stack`.
    depth: usize,
    /// Three-point method, rules other than HalfCycles: the starting points discarded by
    /// ASTM step 5, kept because they belong to the residue. `head ++ stack` is the residue.
    head: Vec<Reversal>,
    reversals: u64,
    tally: Tally,
}

impl Counter {
    fn new(method: Method, rule: ResidueRule, stack: Vec<Reversal>) -> Self {
        Self {
            method,
            rule,
            stack,
            depth: 0,
            head: Vec::new(),
            reversals: 0,
            tally: Tally::default(),
        }
    }

    /// The reversals not yet closed, oldest first (without `head`).
    fn live(&self) -> &[Reversal] {
        match self.method {
            Method::ThreePoint => self.stack.get(..self.depth).unwrap_or(&[]),
            Method::FourPoint => &self.stack,
        }
    }

    /// Counts a block of reversals.
    #[inline(always)]
    fn on_block<S: CycleSink + ?Sized>(
        &mut self,
        revs: &[Reversal],
        closed: &mut Closings,
        sink: &mut S,
    ) {
        self.reversals += revs.len() as u64;
        match self.method {
            Method::ThreePoint => {
                let halves = self.rule == ResidueRule::HalfCycles;
                self.three_point(revs, halves, closed, sink);
            }
            Method::FourPoint => {
                let mut stack = std::mem::take(&mut self.stack);
                let mut full = 0u64;
                for &p in revs {
                    stack.push(p);
                    four_point_close(&mut stack, false, sink, &mut full);
                }
                self.tally.full += full;
                self.stack = stack;
            }
        }
    }

    /// ASTM E1049-85 §5.4.4 steps 1–5 for a block of reversals: for each new reversal `c`,
    /// while the new range X (from the top of the stack to `c`) is at least the previous
    /// range Y, count Y and discard its points; then push `c`. With `halves`, a range Y that
    /// contains the starting point is counted as a half cycle (step 5); otherwise its first
    /// point is moved to `head` (kept for the residue).
    ///
    /// The closed cycles are collected in `closed` and handed to the sink after the block
    /// (or when the buffer is full), in counting order. Whether a new reversal closes a
    /// cycle is as good as random for a random signal, so the common case — at most one
    /// full cycle closed, on a stack of at least four reversals — is done without a branch
    /// that depends on the outcome: the candidate cycle (the two top reversals) is written
    /// to the buffer in any case, the buffer position and stack depth advance by the outcome
    /// of the comparison, and the values of the four top reversals, kept in registers, are
    /// shifted by selects. Only a second cycle closed by the same reversal (about one
    /// reversal in eleven for a random walk) and a shallow stack (step 5) take the general
    /// loop.
    #[inline(never)]
    fn three_point<S: CycleSink + ?Sized>(
        &mut self,
        revs: &[Reversal],
        halves: bool,
        closed: &mut Closings,
        sink: &mut S,
    ) {
        let need = self.depth + revs.len() + 1;
        if self.stack.len() < need {
            self.stack.resize(need.max(2 * self.stack.len()), NOWHERE);
        }
        let Counter {
            stack,
            depth,
            head,
            tally,
            ..
        } = self;
        let closed: &mut [Closed; CLOSED] = &mut closed.0;
        let st = &mut stack[..];
        let mut len = *depth;
        let mut k = 0usize;
        let mut top = Top::load(st, len);
        // The reversal pushed last (the top of the stack while len ≥ 1).
        let mut prev = st.get(len.wrapping_sub(1)).copied().unwrap_or(NOWHERE);
        for &c in revs {
            if k == CLOSED {
                flush(closed, k, tally, sink);
                k = 0;
            }
            if len >= 4 {
                // Stack … w z a b: X = |c − b| against Y = |b − a|.
                let x = range_bits(c.value, top.b);
                let pop = x >= top.y;
                // The candidate cycle: a (copied from the stack) and b (the reversal pushed
                // last, still in registers).
                let a = st.get(len - 2).copied().unwrap_or(NOWHERE);
                closed[k & (CLOSED - 1)] = Closed {
                    a,
                    b: prev,
                    half: false,
                };
                k += usize::from(pop);
                // After a pop the top is z, and c closes a second cycle when
                // |c − z| ≥ |z − w|. Without a pop the same test with the ranges of the
                // unchanged stack, X ≥ Y, is false: no branch depends on `pop`.
                let y_pop = range_bits(c.value, top.z);
                let y = select_unpredictable(pop, y_pop, x);
                if y < select_unpredictable(pop, range_bits(top.z, top.w), top.y) {
                    // The reversal below w (only needed when the stack stays at least four
                    // deep after the pop).
                    let v = st.get(len.wrapping_sub(5)).map_or(0.0, |r| r.value);
                    len -= 2 * usize::from(pop);
                    top = Top {
                        w: select_value(pop, v, top.z),
                        z: select_value(pop, top.w, top.a),
                        a: select_value(pop, top.z, top.b),
                        b: c.value,
                        y,
                    };
                    if let Some(slot) = st.get_mut(len) {
                        *slot = c;
                    }
                    len += 1;
                    prev = c;
                    continue;
                }
                len -= 2 * usize::from(pop);
            }
            (len, k) = general(st, len, k, halves, c, closed, head, tally, sink);
            if let Some(slot) = st.get_mut(len) {
                *slot = c;
            }
            len += 1;
            prev = c;
            top = Top::load(st, len);
        }
        flush(closed, k, tally, sink);
        *depth = len;
    }
}

/// Counts of the cycle records emitted.
#[derive(Debug, Clone, Copy, Default)]
struct Tally {
    /// Full cycles.
    full: u64,
    /// Half cycles.
    half: u64,
    /// Half cycles of the residue (all of them, for the three-point method).
    residue_half: u64,
}

/// Hands the first `k` closed cycles to the sink, in order (kept out of the counting loop,
/// whose values then stay in registers).
#[inline(never)]
fn flush<S: CycleSink + ?Sized>(
    closed: &[Closed; CLOSED],
    k: usize,
    tally: &mut Tally,
    sink: &mut S,
) {
    let mut half = 0;
    let mut batch = [Cycle::between(0, 0.0, 0, 0.0, 0.0, false); BATCH];
    for group in closed.get(..k).unwrap_or(&[]).chunks(BATCH) {
        for (out, c) in batch.iter_mut().zip(group) {
            half += u64::from(c.half);
            let count = if c.half { 0.5 } else { 1.0 };
            *out = Cycle::between(c.a.index, c.a.value, c.b.index, c.b.value, count, c.half);
        }
        sink.cycles(batch.get(..group.len()).unwrap_or(&[]));
    }
    tally.full += k as u64 - half;
    tally.half += half;
    tally.residue_half += half;
}

/// The general three-point loop for the new reversal `c` on `st[..len]`, with `k` cycles in
/// `closed`: closes every range it can (full cycles, and the step-5 half cycle). Does not
/// push `c`. Returns the new `len` and `k`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn general<S: CycleSink + ?Sized>(
    st: &mut [Reversal],
    mut len: usize,
    mut k: usize,
    halves: bool,
    c: Reversal,
    closed: &mut [Closed; CLOSED],
    head: &mut Vec<Reversal>,
    tally: &mut Tally,
    sink: &mut S,
) -> (usize, usize) {
    while let Some(&[a, b]) = st.get(len.wrapping_sub(2)..len) {
        let x = (c.value - b.value).abs();
        let y = (b.value - a.value).abs();
        if x < y {
            break;
        }
        if k == CLOSED {
            flush(closed, k, tally, sink);
            k = 0;
        }
        if len == 2 {
            // Step 5: Y contains the starting point S.
            if halves {
                closed[k & (CLOSED - 1)] = Closed { a, b, half: true };
                k += 1;
            } else {
                head.push(a);
            }
            st[0] = b;
            len = 1;
            break;
        }
        // Step 4: count Y as one cycle, discard its peak and valley.
        closed[k & (CLOSED - 1)] = Closed { a, b, half: false };
        k += 1;
        len -= 2;
    }
    (len, k)
}

/// Feeds the reversals of the detector to the counter.
struct Feed<'a, S: ?Sized> {
    counter: &'a mut Counter,
    closed: &'a mut Closings,
    sink: &'a mut S,
}

impl<S: CycleSink + ?Sized> ReversalSink for Feed<'_, S> {
    #[inline(always)]
    fn reversal(&mut self, r: Reversal) {
        self.counter.on_block(&[r], self.closed, self.sink);
    }

    #[inline(always)]
    fn block(&mut self, rs: &[Reversal]) {
        self.counter.on_block(rs, self.closed, self.sink);
    }
}

/// The buffer of closed cycles of the three-point method: only live while a block of
/// reversals is counted (emptied to the sink at the end of the block), so it can be shared by
/// the counters of many signals counted one after the other.
#[derive(Debug, Clone)]
pub(crate) struct Closings(Box<[Closed; CLOSED]>);

impl Closings {
    fn new() -> Self {
        Self(Box::new(
            [Closed {
                a: NOWHERE,
                b: NOWHERE,
                half: false,
            }; CLOSED],
        ))
    }
}

/// The scratch space of a counter between two blocks of samples (about 26 kB: the reversals
/// of a block and the closed cycles). It holds nothing from one call to the next, so the
/// counters of many signals counted one after the other (the locations of
/// [`crate::MultiDamage`]) share one, which stays in the cache.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    buf: Scratch,
    closed: Closings,
}

impl Default for Workspace {
    fn default() -> Self {
        Self::new()
    }
}

impl Workspace {
    pub(crate) fn new() -> Self {
        Self {
            buf: scratch(),
            closed: Closings::new(),
        }
    }
}

/// The state of a streaming counter that lives from chunk to chunk (the detector and the
/// residue; a few hundred bytes plus the stack), without its [`Workspace`].
#[derive(Debug, Clone)]
pub(crate) struct CounterState {
    tracker: Tracker,
    counter: Counter,
}

impl CounterState {
    pub(crate) fn new(options: RainflowOptions) -> Result<Self, RainflowError> {
        options.validate()?;
        Ok(Self::build(
            options.method,
            options.residue,
            options.hysteresis,
        ))
    }

    fn build(method: Method, rule: ResidueRule, h: f64) -> Self {
        Self {
            tracker: Tracker::new(h),
            counter: Counter::new(method, rule, Vec::new()),
        }
    }

    /// Counts a chunk of **finite** samples (checked by the caller) with the scratch space
    /// `work`.
    #[inline]
    pub(crate) fn push_finite<S: CycleSink + ?Sized>(
        &mut self,
        chunk: &[f64],
        work: &mut Workspace,
        sink: &mut S,
    ) {
        self.tracker.run(
            chunk,
            &mut work.buf,
            &mut Feed {
                counter: &mut self.counter,
                closed: &mut work.closed,
                sink,
            },
        );
    }

    /// Like [`Rainflow::push`], with the scratch space `work`.
    pub(crate) fn push<S: CycleSink + ?Sized>(
        &mut self,
        chunk: &[f64],
        work: &mut Workspace,
        sink: &mut S,
    ) -> Result<(), RainflowError> {
        if let Some(i) = first_non_finite(chunk) {
            return Err(RainflowError::NonFinite {
                index: self.tracker.samples() + i,
                value: chunk[i],
            });
        }
        self.push_finite(chunk, work, sink);
        Ok(())
    }
}

/// Streaming rainflow counter (see the [module docs](self)).
///
/// ```
/// use fatigue::{Rainflow, ResidueRule, Cycle};
/// let mut rf = Rainflow::new(ResidueRule::HalfCycles);
/// let mut cycles: Vec<Cycle> = Vec::new();
/// rf.push(&[-2.0, 1.0, -3.0, 5.0], &mut cycles)?;
/// rf.push(&[-1.0, 3.0, -4.0, 4.0, -2.0], &mut cycles)?;
/// let summary = rf.finish(&mut cycles);
/// let total: f64 = cycles.iter().map(|c| c.count).sum();
/// assert_eq!(total, 4.0); // ASTM E1049-85 Fig. 6: 8 ranges between 9 reversals
/// assert_eq!(summary.reversals, 9);
/// # Ok::<(), fatigue::RainflowError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Rainflow {
    state: CounterState,
    work: Workspace,
}

impl Rainflow {
    /// A three-point (ASTM E1049-85) counter without hysteresis gate, with residue `rule`.
    pub fn new(rule: ResidueRule) -> Self {
        Self::build(Method::ThreePoint, rule, 0.0)
    }

    /// A counter with the given options. Error (key `hysteresis`) for a negative or
    /// non-finite gate.
    pub fn with_options(options: RainflowOptions) -> Result<Self, RainflowError> {
        options.validate()?;
        Ok(Self::build(
            options.method,
            options.residue,
            options.hysteresis,
        ))
    }

    fn build(method: Method, rule: ResidueRule, h: f64) -> Self {
        Self::from_state(CounterState::build(method, rule, h), Workspace::new())
    }

    /// A counter from its state and a scratch space.
    pub(crate) fn from_state(state: CounterState, work: Workspace) -> Self {
        Self { state, work }
    }

    /// Counts the next chunk of samples; cycles closed so far are sent to `sink`.
    ///
    /// A chunk containing NaN or ±inf is rejected as a whole with
    /// [`RainflowError::NonFinite`] (global sample index); nothing of it is counted and the
    /// counter can continue with the next chunk.
    pub fn push<S: CycleSink + ?Sized>(
        &mut self,
        chunk: &[f64],
        sink: &mut S,
    ) -> Result<(), RainflowError> {
        self.state.push(chunk, &mut self.work, sink)
    }

    /// The current residue: reversals not yet closed, oldest first (not including the
    /// pending last extreme, which is only confirmed by later samples or by `finish`).
    /// For the three-point method with [`ResidueRule::HalfCycles`], the part already
    /// counted as half cycles is not included.
    pub fn residue(&self) -> Vec<Reversal> {
        let c = &self.state.counter;
        let mut r = c.head.clone();
        r.extend_from_slice(c.live());
        r
    }

    /// Ends the signal: confirms the last extreme, applies the residue rule and returns the
    /// [`Summary`].
    pub fn finish<S: CycleSink + ?Sized>(self, sink: &mut S) -> Summary {
        self.finish_with_residue(sink).0
    }

    /// Like [`Rainflow::finish`], and also returns the residue as it was when the signal
    /// ended, before the residue rule was applied (oldest first; for the three-point method
    /// with [`ResidueRule::HalfCycles`] without the part already counted while streaming).
    pub fn finish_with_residue<S: CycleSink + ?Sized>(
        mut self,
        sink: &mut S,
    ) -> (Summary, Vec<Reversal>) {
        self.end(sink)
    }

    /// Like [`Rainflow::finish`], and gives the scratch space back for another counter.
    pub(crate) fn finish_keep<S: CycleSink + ?Sized>(
        mut self,
        sink: &mut S,
    ) -> (Summary, Workspace) {
        let (summary, _) = self.end(sink);
        (summary, self.work)
    }

    /// Ends the signal (see [`Rainflow::finish_with_residue`]).
    fn end<S: CycleSink + ?Sized>(&mut self, sink: &mut S) -> (Summary, Vec<Reversal>) {
        let CounterState { tracker, counter } = &mut self.state;
        tracker.finish(&mut Feed {
            counter,
            closed: &mut self.work.closed,
            sink,
        });
        let counter = &mut self.state.counter;
        if counter.method == Method::ThreePoint {
            // From here on the stack is an ordinary vector (`depth` follows its length).
            counter.stack.truncate(counter.depth);
        }
        if counter.method == Method::ThreePoint && counter.rule != ResidueRule::HalfCycles {
            // The residue kept by the three-point method can still hold cycles that ASTM
            // step 5 set aside only because of an exact tie (a range equal to the one that
            // contained the starting point). Close them with the four-point check, so that
            // the residue is the four-point residue, whatever the method.
            let kept = std::mem::take(&mut counter.head);
            let rest = std::mem::take(&mut counter.stack);
            let mut reduced = Vec::with_capacity(kept.len() + rest.len());
            for p in kept.into_iter().chain(rest) {
                reduced.push(p);
                four_point_close(&mut reduced, false, sink, &mut counter.tally.full);
            }
            counter.depth = reduced.len();
            counter.stack = reduced;
        }
        let residue_points = self.residue();
        let c = &mut self.state.counter;
        let residue_reversals = residue_points.len() as u64;
        let mut residue_full = 0;
        match c.rule {
            ResidueRule::HalfCycles => {
                for w in c.stack.windows(2) {
                    if let [a, b] = *w {
                        sink.cycle(&Cycle::between(
                            a.index, a.value, b.index, b.value, 0.5, true,
                        ));
                        c.tally.half += 1;
                        c.tally.residue_half += 1;
                    }
                }
            }
            ResidueRule::Repeated => {
                residue_full = close_repeated(&residue_points, sink);
                c.tally.full += residue_full;
            }
            ResidueRule::Discard => {}
        }
        let summary = Summary {
            samples: self.state.tracker.samples() as u64,
            reversals: c.reversals,
            full_cycles: c.tally.full,
            half_cycles: c.tally.half,
            count: c.tally.full as f64 + 0.5 * c.tally.half as f64,
            residue_reversals,
            residue_count: residue_full as f64 + 0.5 * c.tally.residue_half as f64,
        };
        (summary, residue_points)
    }
}

/// Counts a whole signal with `options` into `sink`.
pub fn count_into<S: CycleSink + ?Sized>(
    signal: &[f64],
    options: RainflowOptions,
    sink: &mut S,
) -> Result<Summary, RainflowError> {
    let mut rf = Rainflow::with_options(options)?;
    rf.push(signal, sink)?;
    Ok(rf.finish(sink))
}

/// Counts a whole signal with the three-point method and residue `rule`; returns all
/// cycles (in counting order) and the summary.
pub fn rainflow(signal: &[f64], rule: ResidueRule) -> Result<(Vec<Cycle>, Summary), RainflowError> {
    let mut cycles = Vec::new();
    let mut rf = Rainflow::new(rule);
    rf.push(signal, &mut cycles)?;
    let summary = rf.finish(&mut cycles);
    Ok((cycles, summary))
}
