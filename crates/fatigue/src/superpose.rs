//! Many locations at once: linear superposition of load channels into one stress signal per
//! location, then streaming rainflow, S-N curve and Miner damage per location.
//!
//! A location `k` has one coefficient per load channel `j` (a unit-load stress, signal unit
//! per load unit, e.g. Pa/N), and the load samples get a per-channel offset `o_j` (a static
//! part) before the superposition:
//!
//! ```text
//! σ_k(t) = Σ_j c_kj (F_j(t) + o_j)          (j in channel order, starting from 0.0)
//! ```
//!
//! Optionally a location is a beam recovery point with a second coefficient set for the shear
//! stress `τ_k(t) = Σ_j d_kj (F_j(t) + o_j)`; the counted scalar is then
//! `PlaneStress::beam(σ, τ).combined(combination)` ([`crate::multiaxial`]: abs-max principal,
//! signed von Mises, or the normal stress alone).
//!
//! [`MultiDamage::push_chunk`] takes the load channels of a chunk as columns, computes the
//! stress of every location block by block (a block of locations × a block of samples, the
//! sums kept in registers; one shifted copy of the loads per chunk is shared by all
//! locations) and feeds each location's streaming rainflow counter ([`crate::Rainflow`]) and
//! damage accumulator ([`crate::DamageAccumulator`]). Nothing is allocated per chunk after
//! the first chunk of the largest size. Location blocks are independent, so with
//! [`MultiDamage::set_parallel`] they run on the rayon pool; every location's arithmetic is
//! the same whatever the thread count, so the results are bit for bit the same.
//!
//! **Exactness.** The stress of a sample is `0.0 + c_0 (F_0 + o_0) + c_1 (F_1 + o_1) + …`
//! rounded after every operation, in channel order (no fused multiply-add, no reordering),
//! exactly as [`superpose_reference`] (the slow, obviously right reference kept here and
//! used by the tests) computes it; the rainflow counter is chunk-invariant. The results are
//! therefore bitwise identical to the reference and independent of the chunking.
//!
//! **Memory.** Per location a rainflow counter (about 27 kB of fixed scratch buffers plus the
//! residue stack) and a damage accumulator; per chunk one copy of the loads.
//!
//! ```
//! use fatigue::superpose::{MultiDamage, Superposition};
//! use fatigue::{BelowKnee, DamageAccumulator, MeanStressCorrection, RainflowOptions, SnCurve, StressMeasure};
//! // Two locations on one channel: 1 Pa/N and 2 Pa/N.
//! let sup = Superposition::new(1, vec![1.0, 2.0], vec![0.0])?;
//! let sn = SnCurve::new(StressMeasure::Range, 100e6, 2e6, 3.0, BelowKnee::Elementary)?;
//! let acc = DamageAccumulator::new(sn, MeanStressCorrection::None)?;
//! let mut md = MultiDamage::new(sup, vec![acc], RainflowOptions::default())?;
//! md.push_chunk(&[&[0.0, 100e6, 0.0, 100e6, 0.0][..]])?;
//! let out = md.finish();
//! // Two full cycles of 100 MPa and 200 MPa: N = 2e6 and 2.5e5.
//! assert!((out[0].damage.damage - 2.0 / 2e6).abs() < 1e-18);
//! assert!((out[1].damage.damage - 2.0 / 2.5e5).abs() < 1e-18);
//! assert_eq!(out[1].max, 200e6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::cycle::{Cycle, CycleSink};
use crate::damage::{DamageAccumulator, DamageReport};
use crate::error::RainflowError;
use crate::multiaxial::{
    Combination, PlaneStress, StressState, beam_abs_max_principal_fast, beam_square_safe,
};
use crate::rainflow::{CounterState, Rainflow, RainflowOptions, Workspace, count_into};

/// Locations per block of the stress computation (rows whose sums share one read of the
/// loads).
const LOCATION_BLOCK: usize = 4;
/// Samples per block of the stress computation (4 rows × 1024 samples × 8 bytes = 32 kB of
/// stresses, in L1/L2, handed to the rainflow counters block by block).
const SAMPLE_BLOCK: usize = 1024;
/// Below this many location-samples per chunk the blocks run on the calling thread even
/// when parallel (rayon's overhead would dominate).
const PARALLEL_MIN: usize = 1 << 16;

/// Errors of the superposition kernel; every variant names what was wrong and where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SuperposeError {
    /// A vector has the wrong length.
    #[error("{what}: expected {expected} values, got {found}")]
    Shape {
        /// The argument (`coefficients`, `offsets`, `shear`, `combination`, `damage`,
        /// `loads`, `loads[j]`).
        what: String,
        /// The length expected.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A coefficient or offset is NaN or infinite.
    #[error("{what}[{index}]: expected a finite number, got {value}")]
    NonFinite {
        /// The argument (`coefficients`, `offsets`, `shear`).
        what: &'static str,
        /// Flat index in it (row-major `location * channels + channel` for coefficients).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A load sample is NaN or infinite; the chunk was rejected as a whole (nothing of it
    /// was counted).
    #[error("load channel {channel}, sample {sample}: expected a finite load, got {value}")]
    Load {
        /// Channel (column) index.
        channel: usize,
        /// Global sample index (counted from the first sample of the first chunk).
        sample: u64,
        /// The value.
        value: f64,
    },
    /// The rainflow counter of a location failed (a superposed stress overflowed to ±inf).
    #[error("location {location}: {source}")]
    Rainflow {
        /// Location index.
        location: usize,
        /// The counter's error.
        #[source]
        source: RainflowError,
    },
}

/// The superposition: coefficients (locations × channels, row-major), channel offsets and
/// the optional shear coefficients of beam recovery points.
#[derive(Debug, Clone, PartialEq)]
pub struct Superposition {
    channels: usize,
    locations: usize,
    /// Normal-stress coefficients c_kj, row-major [signal unit per load unit].
    normal: Vec<f64>,
    /// Offsets o_j added to every load sample [load unit].
    offsets: Vec<f64>,
    /// Shear coefficients d_kj (same shape as `normal`), if any [signal unit per load unit].
    shear: Option<Vec<f64>>,
    /// Per location: how (σ, τ) become the counted scalar (only with `shear`).
    combination: Vec<Combination>,
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), SuperposeError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(SuperposeError::NonFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

fn check_len(what: &str, expected: usize, found: usize) -> Result<(), SuperposeError> {
    if expected == found {
        Ok(())
    } else {
        Err(SuperposeError::Shape {
            what: what.to_string(),
            expected,
            found,
        })
    }
}

impl Superposition {
    /// `channels` load channels; `coefficients` row-major, `locations × channels`
    /// [signal unit per load unit]; `offsets` one per channel [load unit]. The number of
    /// locations is `coefficients.len() / channels` (0 channels: no location).
    pub fn new(
        channels: usize,
        coefficients: Vec<f64>,
        offsets: Vec<f64>,
    ) -> Result<Self, SuperposeError> {
        check_len("offsets", channels, offsets.len())?;
        let locations = coefficients.len().checked_div(channels).unwrap_or(0);
        check_len("coefficients", locations * channels, coefficients.len())?;
        check_finite("coefficients", &coefficients)?;
        check_finite("offsets", &offsets)?;
        Ok(Self {
            channels,
            locations,
            normal: coefficients,
            offsets,
            shear: None,
            combination: Vec::new(),
        })
    }

    /// Makes the locations beam recovery points: `shear` holds the shear-stress coefficients
    /// (same shape as the normal ones), `combination` one entry per location
    /// ([`Combination::Normal`] counts σ alone, bit for bit as without shear).
    pub fn with_shear(
        mut self,
        shear: Vec<f64>,
        combination: Vec<Combination>,
    ) -> Result<Self, SuperposeError> {
        check_len("shear", self.normal.len(), shear.len())?;
        check_len("combination", self.locations, combination.len())?;
        check_finite("shear", &shear)?;
        self.shear = Some(shear);
        self.combination = combination;
        Ok(self)
    }

    /// The superposition of the locations `rows` only, in that order (an index beyond the
    /// last location is an error).
    pub fn select(&self, rows: &[usize]) -> Result<Superposition, SuperposeError> {
        let ch = self.channels;
        let pick = |v: &[f64]| -> Result<Vec<f64>, SuperposeError> {
            let mut out = Vec::with_capacity(rows.len() * ch);
            for &k in rows {
                let row = v.get(k * ch..(k + 1) * ch).ok_or(SuperposeError::Shape {
                    what: "rows".into(),
                    expected: self.locations,
                    found: k + 1,
                })?;
                out.extend_from_slice(row);
            }
            Ok(out)
        };
        Ok(Superposition {
            channels: ch,
            locations: rows.len(),
            normal: pick(&self.normal)?,
            offsets: self.offsets.clone(),
            shear: match &self.shear {
                Some(s) => Some(pick(s)?),
                None => None,
            },
            combination: match self.shear {
                Some(_) => rows.iter().map(|&k| self.combination_of(k)).collect(),
                None => Vec::new(),
            },
        })
    }

    /// The normal-stress coefficients of location `k` (`None` beyond the last).
    pub(crate) fn normal_row(&self, k: usize) -> Option<&[f64]> {
        self.normal.get(k * self.channels..(k + 1) * self.channels)
    }

    /// The shear-stress coefficients of location `k` (`None` without shear).
    pub(crate) fn shear_row(&self, k: usize) -> Option<&[f64]> {
        self.shear
            .as_ref()?
            .get(k * self.channels..(k + 1) * self.channels)
    }

    /// The channel offsets o_j [load unit].
    pub(crate) fn offsets(&self) -> &[f64] {
        &self.offsets
    }

    /// Number of load channels.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Number of locations.
    pub fn locations(&self) -> usize {
        self.locations
    }

    /// The combination of location `k` (`Normal` without shear).
    pub(crate) fn combination_of(&self, k: usize) -> Combination {
        if self.shear.is_some() {
            self.combination
                .get(k)
                .copied()
                .unwrap_or(Combination::Normal)
        } else {
            Combination::Normal
        }
    }

    /// Checks a chunk (shape, finite loads; `first` the global index of its first sample)
    /// and writes the shifted loads `F_j + o_j`, channel by channel, into `shifted` (once per
    /// chunk for all locations); the chunk's length.
    fn shift_loads(
        &self,
        loads: &[&[f64]],
        first: u64,
        shifted: &mut Vec<f64>,
    ) -> Result<usize, SuperposeError> {
        let n = self.check_loads(loads)?;
        for (channel, col) in loads.iter().enumerate() {
            if let Some(i) = col.iter().position(|x| !x.is_finite()) {
                return Err(SuperposeError::Load {
                    channel,
                    sample: first + i as u64,
                    value: col[i],
                });
            }
        }
        shifted.clear();
        for (col, &o) in loads.iter().zip(&self.offsets) {
            shifted.extend(col.iter().map(|&f| f + o));
        }
        Ok(n)
    }

    fn check_loads(&self, loads: &[&[f64]]) -> Result<usize, SuperposeError> {
        check_len("loads", self.channels, loads.len())?;
        let n = loads.first().map_or(0, |c| c.len());
        for (j, c) in loads.iter().enumerate() {
            check_len(&format!("loads[{j}]"), n, c.len())?;
        }
        Ok(n)
    }
}

/// The result at one location.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LocationDamage {
    /// Miner damage, cycles and residue share (see [`DamageReport`]).
    pub damage: DamageReport,
    /// Lowest counted stress [signal unit] (+inf without samples).
    pub min: f64,
    /// Highest counted stress [signal unit] (−inf without samples).
    pub max: f64,
}

/// One location's streaming state.
#[derive(Debug, Clone)]
struct Station {
    /// The rainflow counter without its scratch space (shared, see [`Workspace`]).
    rainflow: CounterState,
    damage: DamageAccumulator,
    min: f64,
    max: f64,
}

/// A block of up to [`LOCATION_BLOCK`] consecutive locations with its stress buffers.
#[derive(Debug, Clone)]
struct Block {
    /// Index of the first location.
    first: usize,
    /// Locations in the block (1..=LOCATION_BLOCK).
    rows: usize,
    stations: Vec<Station>,
    /// The normal-stress coefficients of the block, channel by channel: `ct[j][r]` of the
    /// block's row r (rows beyond the last location are zero).
    ct: Vec<[f64; LOCATION_BLOCK]>,
    /// The shear-stress coefficients, laid out as `ct` (empty without shear).
    dt: Vec<[f64; LOCATION_BLOCK]>,
    /// Whether some row of the block combines σ with τ (needs the shear rows).
    combines: bool,
    /// Bit r set: row r is counted as its normal stress (needs the row statistics of σ).
    plain: u8,
    /// Every row is a beam point counted as its abs-max principal stress: the fused kernel
    /// ([`principal_rows`]) computes σ, τ and the principal stress in one pass.
    all_principal: bool,
    /// Stresses, `LOCATION_BLOCK × SAMPLE_BLOCK`, row by row.
    sigma: Vec<f64>,
    /// Shear stresses, same shape (empty without shear).
    tau: Vec<f64>,
}

/// The instruction set of the stress kernel, chosen once from what the CPU has. The
/// arithmetic (multiplications and additions in channel order, no fused multiply-add) is
/// the same in every variant, so the results are too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Isa {
    /// Any CPU (on x86-64: SSE2, 2 samples per instruction).
    Base,
    /// AVX2: 4 samples per instruction.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// AVX-512: 8 samples per instruction.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    pub(crate) fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Base
    }
}

/// Streaming damage at many locations (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct MultiDamage {
    sup: Superposition,
    blocks: Vec<Block>,
    /// The loads of the current chunk plus the offsets, channel by channel.
    shifted: Vec<f64>,
    samples: u64,
    parallel: bool,
    /// One counter scratch space per task of a chunk (the blocks of a task share it).
    works: Vec<Workspace>,
    isa: Isa,
}

impl MultiDamage {
    /// A kernel for `sup`, with `damage` the damage accumulator of each location (one per
    /// location, or a single one used for all) and the rainflow `options`.
    pub fn new(
        sup: Superposition,
        damage: Vec<DamageAccumulator>,
        options: RainflowOptions,
    ) -> Result<Self, SuperposeError> {
        let m = sup.locations;
        if damage.len() != 1 {
            check_len("damage", m, damage.len())?;
        }
        let mut blocks = Block::all(&sup);
        for b in &mut blocks {
            b.stations.reserve(b.rows);
            for k in b.first..b.first + b.rows {
                let Some(acc) = damage.get(k).or(damage.first()).cloned() else {
                    check_len("damage", m, damage.len())?;
                    continue;
                };
                b.stations.push(Station {
                    rainflow: CounterState::new(options).map_err(|source| {
                        SuperposeError::Rainflow {
                            location: k,
                            source,
                        }
                    })?,
                    damage: acc,
                    min: f64::INFINITY,
                    max: f64::NEG_INFINITY,
                });
            }
        }
        Ok(Self {
            sup,
            blocks,
            shifted: Vec::new(),
            samples: 0,
            parallel: false,
            works: vec![Workspace::new()],
            isa: Isa::detect(),
        })
    }

    /// Runs the location blocks of a chunk on the rayon pool (`true`) or on the calling
    /// thread (`false`, the default). The results do not depend on it.
    pub fn set_parallel(&mut self, parallel: bool) {
        self.parallel = parallel;
    }

    /// Test hook: runs the stress rows with the vector width `lanes` (2: baseline, 4: AVX2,
    /// 8: AVX-512) instead of the widest the CPU has; `false` (and no change) when the CPU
    /// lacks it. The results are bit-identical on every width.
    #[doc(hidden)]
    pub fn force_lanes(&mut self, lanes: usize) -> bool {
        let isa = match lanes {
            2 => Some(Isa::Base),
            #[cfg(target_arch = "x86_64")]
            4 if std::arch::is_x86_feature_detected!("avx2") => Some(Isa::Avx2),
            #[cfg(target_arch = "x86_64")]
            8 if std::arch::is_x86_feature_detected!("avx512f") => Some(Isa::Avx512),
            _ => None,
        };
        if let Some(isa) = isa {
            self.isa = isa;
        }
        isa.is_some()
    }

    /// The superposition.
    pub fn superposition(&self) -> &Superposition {
        &self.sup
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Counts the next chunk: `loads[j]` is channel j's samples (all of the same length)
    /// [load unit]. A chunk with a non-finite load is rejected as a whole.
    pub fn push_chunk(&mut self, loads: &[&[f64]]) -> Result<(), SuperposeError> {
        let n = self
            .sup
            .shift_loads(loads, self.samples, &mut self.shifted)?;
        let sup = &self.sup;
        let shifted = &self.shifted[..];
        let isa = self.isa;
        let nb = self.blocks.len();
        let result = if self.parallel && n * sup.locations >= PARALLEL_MIN && nb > 1 {
            // Contiguous runs of blocks, a few per thread (for balance when the machine is
            // shared), each with its own counter scratch space; collected in order.
            let tasks = (TASKS_PER_THREAD * rayon::current_num_threads()).clamp(1, nb);
            let per = nb.div_ceil(tasks);
            let tasks = nb.div_ceil(per);
            if self.works.len() < tasks {
                self.works.resize_with(tasks, Workspace::new);
            }
            let results: Vec<Result<(), SuperposeError>> = self
                .blocks
                .par_chunks_mut(per)
                .zip(self.works.par_iter_mut())
                .map(|(bs, work)| {
                    bs.iter_mut()
                        .try_for_each(|b| b.push(sup, shifted, n, isa, work))
                })
                .collect();
            results.into_iter().collect()
        } else {
            // On the calling thread: stop at the first error (rare).
            let work = &mut self.works[0];
            self.blocks
                .iter_mut()
                .try_for_each(|b| b.push(sup, shifted, n, isa, work))
        };
        self.samples += n as u64;
        result
    }

    /// Counts held signals (`loads[j]` channel j's samples) in chunks of [`HELD_CHUNK`]
    /// samples, so that the shifted copy stays small; the same results as one chunk.
    pub fn push_held(&mut self, loads: &[&[f64]]) -> Result<(), SuperposeError> {
        for_chunks(loads, |c| self.push_chunk(c))
    }

    /// Ends the signals: the residue of each location is counted by the residue rule; the
    /// per-location results, in location order.
    pub fn finish(self) -> Vec<LocationDamage> {
        let mut out = Vec::with_capacity(self.sup.locations);
        let mut work = self.works.into_iter().next();
        for b in self.blocks {
            for mut st in b.stations {
                let rf = Rainflow::from_state(st.rainflow, work.take().unwrap_or_default());
                let (_, w) = rf.finish_keep(&mut st.damage);
                work = Some(w);
                out.push(LocationDamage {
                    damage: st.damage.report(),
                    min: st.min,
                    max: st.max,
                });
            }
        }
        out
    }
}

/// Per location: the range and the total variation of the counted stress (see
/// [`StressEnvelopes`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// Lowest counted stress [signal unit] (+inf without samples).
    pub min: f64,
    /// Highest counted stress [signal unit] (−inf without samples).
    pub max: f64,
    /// Total variation `Σ_t |s(t+1) − s(t)|` of the counted stress [signal unit]; NaN when
    /// a counted stress was not finite.
    pub variation: f64,
}

impl Envelope {
    const EMPTY: Envelope = Envelope {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        variation: 0.0,
    };

    /// `max − min` [signal unit] (0 without samples).
    pub fn range(&self) -> f64 {
        if self.max >= self.min {
            self.max - self.min
        } else {
            0.0
        }
    }
}

/// One location's running envelope.
#[derive(Debug, Clone, Copy)]
struct EnvelopeState {
    env: Envelope,
    /// The last stress of the previous window (NaN before the first sample).
    last: f64,
}

impl EnvelopeState {
    const NEW: EnvelopeState = EnvelopeState {
        env: Envelope::EMPTY,
        last: f64::NAN,
    };

    /// Adds the stresses `s` (the next samples of the location), with the instruction set
    /// `isa` (the variation's lanes are fixed, so its rounding is the same on every one).
    fn push(&mut self, s: &[f64], isa: Isa) {
        match isa {
            Isa::Base => self.push_lanes(s),
            // SAFETY: `Isa::detect` chose the variant because the CPU has the feature.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.push_avx2(s) },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { self.push_avx512(s) },
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn push_avx2(&mut self, s: &[f64]) {
        self.push_lanes(s)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn push_avx512(&mut self, s: &[f64]) {
        self.push_lanes(s)
    }

    /// One pass: the absolute differences of consecutive samples summed in eight lanes
    /// (merged in lane order), minimum and maximum by compare-and-select. A non-finite
    /// stress leaves the variation infinite or NaN (a difference with ±inf or NaN), which
    /// [`crate::screen::damage_bound`] takes as "no bound".
    #[inline(always)]
    fn push_lanes(&mut self, s: &[f64]) {
        const L: usize = 8;
        let (Some(&first), Some(&last)) = (s.first(), s.last()) else {
            return;
        };
        let mut tv = [0.0f64; L];
        let mut lo = [self.env.min; L];
        let mut hi = [self.env.max; L];
        let (now, before) = (&s[1..], &s[..s.len() - 1]);
        let whole = now.len() - now.len() % L;
        for (a, b) in now.chunks_exact(L).zip(before.chunks_exact(L)) {
            for l in 0..L {
                tv[l] += (a[l] - b[l]).abs();
                lo[l] = if a[l] < lo[l] { a[l] } else { lo[l] };
                hi[l] = if a[l] > hi[l] { a[l] } else { hi[l] };
            }
        }
        let mut v = if self.last.is_nan() {
            0.0
        } else {
            (first - self.last).abs()
        };
        let (mut min, mut max) = (first.min(self.env.min), first.max(self.env.max));
        for l in 0..L {
            v += tv[l];
            min = min.min(lo[l]);
            max = max.max(hi[l]);
        }
        for (a, b) in now[whole..].iter().zip(&before[whole..]) {
            v += (a - b).abs();
            min = min.min(*a);
            max = max.max(*a);
        }
        self.env.variation += v;
        if !first.is_finite() {
            self.env.variation = f64::NAN;
        }
        self.env.min = min;
        self.env.max = max;
        self.last = last;
    }
}

/// Streaming envelopes (range and total variation, [`Envelope`]) of the counted stress at
/// many locations: the stresses of [`MultiDamage`] (the same kernels, the same values),
/// without rainflow counting. About a third of the cost of counting the same locations; used
/// to bound each location's damage before counting it ([`crate::screen`]).
#[derive(Debug, Clone)]
pub struct StressEnvelopes {
    sup: Superposition,
    blocks: Vec<Block>,
    states: Vec<[EnvelopeState; LOCATION_BLOCK]>,
    shifted: Vec<f64>,
    samples: u64,
    parallel: bool,
    isa: Isa,
}

impl StressEnvelopes {
    /// Envelopes of `sup`'s locations.
    pub fn new(sup: Superposition) -> Self {
        let blocks = Block::all(&sup);
        let states = vec![[EnvelopeState::NEW; LOCATION_BLOCK]; blocks.len()];
        Self {
            sup,
            blocks,
            states,
            shifted: Vec::new(),
            samples: 0,
            parallel: false,
            isa: Isa::detect(),
        }
    }

    /// Runs the location blocks on the rayon pool (the results do not depend on it).
    pub fn set_parallel(&mut self, parallel: bool) {
        self.parallel = parallel;
    }

    /// Adds the next chunk (as [`MultiDamage::push_chunk`], with its checks and errors).
    pub fn push_chunk(&mut self, loads: &[&[f64]]) -> Result<(), SuperposeError> {
        let n = self
            .sup
            .shift_loads(loads, self.samples, &mut self.shifted)?;
        let sup = &self.sup;
        let shifted = &self.shifted[..];
        let isa = self.isa;
        let run = |b: &mut Block, st: &mut [EnvelopeState; LOCATION_BLOCK]| {
            let mut t0 = 0;
            while t0 < n {
                let m = SAMPLE_BLOCK.min(n - t0);
                b.counted_rows(sup, Window { shifted, n, t0, m }, isa);
                for (r, st) in st.iter_mut().enumerate().take(b.rows) {
                    st.push(&b.sigma[r * SAMPLE_BLOCK..r * SAMPLE_BLOCK + m], isa);
                }
                t0 += m;
            }
        };
        if self.parallel && n * sup.locations >= PARALLEL_MIN && self.blocks.len() > 1 {
            self.blocks
                .par_iter_mut()
                .zip(self.states.par_iter_mut())
                .with_min_len(4)
                .for_each(|(b, st)| run(b, st));
        } else {
            for (b, st) in self.blocks.iter_mut().zip(&mut self.states) {
                run(b, st);
            }
        }
        self.samples += n as u64;
        Ok(())
    }

    /// Adds held signals in chunks of [`HELD_CHUNK`] samples (as [`MultiDamage::push_held`]).
    pub fn push_held(&mut self, loads: &[&[f64]]) -> Result<(), SuperposeError> {
        for_chunks(loads, |c| self.push_chunk(c))
    }

    /// The envelope of each location, in location order.
    pub fn finish(self) -> Vec<Envelope> {
        self.blocks
            .iter()
            .zip(&self.states)
            .flat_map(|(b, st)| st[..b.rows].iter().map(|s| s.env))
            .collect()
    }
}

/// Samples per chunk of [`MultiDamage::push_held`] and [`StressEnvelopes::push_held`].
pub const HELD_CHUNK: usize = 1 << 16;

/// Calls `f` with consecutive chunks of at most [`HELD_CHUNK`] samples of every channel.
fn for_chunks(
    loads: &[&[f64]],
    mut f: impl FnMut(&[&[f64]]) -> Result<(), SuperposeError>,
) -> Result<(), SuperposeError> {
    let n = loads.first().map_or(0, |c| c.len());
    let mut t0 = 0;
    while t0 < n {
        let t1 = (t0 + HELD_CHUNK).min(n);
        let cols: Vec<&[f64]> = loads.iter().map(|c| c.get(t0..t1).unwrap_or(&[])).collect();
        f(&cols)?;
        t0 = t1;
    }
    Ok(())
}

/// Tasks per rayon thread in a parallel chunk.
const TASKS_PER_THREAD: usize = 4;

/// Samples `t0..t0 + m` of a chunk of `n` samples per channel: `shifted[j n + t]` is
/// channel j's shifted load at sample t.
#[derive(Debug, Clone, Copy)]
struct Window<'a> {
    shifted: &'a [f64],
    n: usize,
    t0: usize,
    m: usize,
}

/// Minimum, maximum and finiteness of a stress row.
#[derive(Debug, Clone, Copy)]
struct RowStats {
    min: f64,
    max: f64,
    finite: bool,
}

impl RowStats {
    /// The statistics of a row that were not asked for (never read).
    const UNUSED: Self = Self {
        min: f64::NAN,
        max: f64::NAN,
        finite: false,
    };
}

impl Block {
    /// The blocks of `sup`'s locations, with their coefficients and buffers and no
    /// stations yet.
    fn all(sup: &Superposition) -> Vec<Block> {
        let m = sup.locations;
        let ch = sup.channels;
        let mut blocks = Vec::with_capacity(m.div_ceil(LOCATION_BLOCK));
        for first in (0..m).step_by(LOCATION_BLOCK) {
            let rows = LOCATION_BLOCK.min(m - first);
            let mut ct = vec![[0.0; LOCATION_BLOCK]; ch];
            let mut dt = match sup.shear {
                Some(_) => vec![[0.0; LOCATION_BLOCK]; ch],
                None => Vec::new(),
            };
            let mut plain = 0u8;
            let mut all_principal = sup.shear.is_some();
            for k in first..first + rows {
                let comb = sup.combination_of(k);
                if comb == Combination::Normal {
                    plain |= 1 << (k - first);
                }
                all_principal &= comb == Combination::AbsMaxPrincipal;
                for (j, c) in ct.iter_mut().enumerate() {
                    c[k - first] = sup.normal[k * ch + j];
                }
                if let Some(shear) = &sup.shear {
                    for (j, d) in dt.iter_mut().enumerate() {
                        d[k - first] = shear[k * ch + j];
                    }
                }
            }
            blocks.push(Block {
                first,
                rows,
                stations: Vec::new(),
                ct,
                dt,
                // (without shear every row is plain)
                combines: plain.count_ones() < rows as u32,
                plain,
                all_principal,
                sigma: vec![0.0; LOCATION_BLOCK * SAMPLE_BLOCK],
                tau: if sup.shear.is_some() {
                    vec![0.0; LOCATION_BLOCK * SAMPLE_BLOCK]
                } else {
                    Vec::new()
                },
            });
        }
        blocks
    }

    /// The counted stress of the block's rows for the window's samples into `sigma` (row r
    /// at `r · SAMPLE_BLOCK`), by the kernels and in the order of operations of
    /// [`Block::push`]: the same values.
    fn counted_rows(&mut self, sup: &Superposition, win: Window<'_>, isa: Isa) {
        if self.all_principal
            && principal_rows(isa, &self.ct, &self.dt, win, &mut self.sigma).is_some()
        {
            return;
        }
        stress_rows(isa, &self.ct, win, &mut self.sigma, 0);
        if self.combines {
            stress_rows(isa, &self.dt, win, &mut self.tau, 0);
            for r in 0..self.rows {
                let comb = sup.combination_of(self.first + r);
                if comb != Combination::Normal {
                    let row = r * SAMPLE_BLOCK..r * SAMPLE_BLOCK + win.m;
                    combine_beam_in_place(
                        isa,
                        comb,
                        &mut self.sigma[row.clone()],
                        &self.tau[row],
                        (f64::INFINITY, f64::NEG_INFINITY),
                    );
                }
            }
        }
    }

    /// The chunk for this block's locations: stresses sample block by sample block, each
    /// handed to the locations' counters.
    fn push(
        &mut self,
        sup: &Superposition,
        shifted: &[f64],
        n: usize,
        isa: Isa,
        work: &mut Workspace,
    ) -> Result<(), SuperposeError> {
        let rows = self.rows;
        let mut t0 = 0;
        while t0 < n {
            let m = SAMPLE_BLOCK.min(n - t0);
            let win = Window { shifted, n, t0, m };
            if self.all_principal
                && let Some(ranges) = principal_rows(isa, &self.ct, &self.dt, win, &mut self.sigma)
            {
                // Fused: every σ and τ was square-safe, so every principal stress is finite.
                for (r, (lo, hi)) in ranges.iter().enumerate().take(rows) {
                    let row = r * SAMPLE_BLOCK..r * SAMPLE_BLOCK + m;
                    let st = &mut self.stations[r];
                    st.min = st.min.min(*lo);
                    st.max = st.max.max(*hi);
                    st.rainflow
                        .push_finite(&self.sigma[row], work, &mut st.damage);
                }
                t0 += m;
                continue;
            }
            let stats = stress_rows(isa, &self.ct, win, &mut self.sigma, self.plain);
            if self.combines {
                // The shear rows of the block, by the same kernel (the same arithmetic as
                // the normal rows: from 0.0, in channel order, separate roundings).
                stress_rows(isa, &self.dt, win, &mut self.tau, 0);
            }
            for (r, stat) in stats.iter().enumerate().take(rows) {
                let k = self.first + r;
                let row = r * SAMPLE_BLOCK..r * SAMPLE_BLOCK + m;
                let comb = sup.combination_of(k);
                let st = &mut self.stations[r];
                let sink = &mut st.damage;
                let counted = if comb != Combination::Normal {
                    // Beam recovery point: the combination of (σ, τ) to the counted scalar.
                    (st.min, st.max) = combine_beam_in_place(
                        isa,
                        comb,
                        &mut self.sigma[row.clone()],
                        &self.tau[row.clone()],
                        (st.min, st.max),
                    );
                    st.rainflow.push(&self.sigma[row], work, sink)
                } else if stat.finite {
                    st.min = st.min.min(stat.min);
                    st.max = st.max.max(stat.max);
                    st.rainflow.push_finite(&self.sigma[row], work, sink);
                    Ok(())
                } else {
                    // A stress overflowed: the counter names the sample.
                    let s = &self.sigma[row];
                    (st.min, st.max) = min_max(s, st.min, st.max);
                    st.rainflow.push(s, work, sink)
                };
                counted.map_err(|source| SuperposeError::Rainflow {
                    location: k,
                    source,
                })?;
            }
            t0 += m;
        }
        Ok(())
    }
}

/// The stresses of the [`LOCATION_BLOCK`] rows of a block for samples `t0..t0 + m` of the
/// chunk (`m ≤ SAMPLE_BLOCK`) into `out` (row r at `r · SAMPLE_BLOCK`), with each row's
/// minimum, maximum and finiteness, with the instruction set `isa`.
fn stress_rows(
    isa: Isa,
    ct: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
    stats_of: u8,
) -> [RowStats; LOCATION_BLOCK] {
    match isa {
        Isa::Base => stress_rows_lanes::<4>(ct, win, out, stats_of),
        // SAFETY: `Isa::detect` chose the variant because the CPU has the feature.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { stress_rows_avx2(ct, win, out, stats_of) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { stress_rows_avx512(ct, win, out, stats_of) },
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn stress_rows_avx2(
    ct: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
    stats_of: u8,
) -> [RowStats; LOCATION_BLOCK] {
    stress_rows_lanes::<8>(ct, win, out, stats_of)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn stress_rows_avx512(
    ct: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
    stats_of: u8,
) -> [RowStats; LOCATION_BLOCK] {
    stress_rows_lanes::<16>(ct, win, out, stats_of)
}

/// [`stress_rows`] with `L` samples per row summed in registers at a time: for each group
/// of `L` samples and each channel j, `acc[r] += ct[j][r] · x_j` (from 0.0, in channel order,
/// a rounding after every operation: the reference's arithmetic), then the row statistics
/// of the rows (in L1) in a second pass.
#[inline(always)]
fn stress_rows_lanes<const L: usize>(
    ct: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
    stats_of: u8,
) -> [RowStats; LOCATION_BLOCK] {
    let Window { shifted, n, t0, m } = win;
    let whole = m - m % L;
    let mut i = 0;
    while i < whole {
        let mut acc = [[0.0f64; L]; LOCATION_BLOCK];
        for (j, c) in ct.iter().enumerate() {
            let base = j * n + t0 + i;
            let Some(x) = shifted.get(base..base + L) else {
                break;
            };
            let Ok(x) = <&[f64; L]>::try_from(x) else {
                break;
            };
            for (a, &c) in acc.iter_mut().zip(c) {
                for (a, &x) in a.iter_mut().zip(x) {
                    *a += c * x;
                }
            }
        }
        for (r, a) in acc.iter().enumerate() {
            if let Some(o) = out.get_mut(r * SAMPLE_BLOCK + i..r * SAMPLE_BLOCK + i + L) {
                o.copy_from_slice(a);
            }
        }
        i += L;
    }
    for i in whole..m {
        for r in 0..LOCATION_BLOCK {
            let mut s = 0.0;
            for (j, c) in ct.iter().enumerate() {
                s += c[r] * shifted[j * n + t0 + i];
            }
            out[r * SAMPLE_BLOCK + i] = s;
        }
    }
    // A loop rather than `array::from_fn`: a closure would not inherit the caller's
    // target features.
    let mut stats = [RowStats::UNUSED; LOCATION_BLOCK];
    for (r, st) in stats.iter_mut().enumerate() {
        if stats_of & (1 << r) != 0 {
            *st = row_stats::<L>(&out[r * SAMPLE_BLOCK..r * SAMPLE_BLOCK + m]);
        }
    }
    stats
}

/// The abs-max principal stress of the [`LOCATION_BLOCK`] beam rows of a block for the
/// window's samples, in one pass: for each group of samples the normal and shear stresses
/// of the four rows in registers (the arithmetic of [`stress_rows`]), then the principal
/// stress by the operations of `multiaxial::beam_abs_max_principal_fast` (the same bits), into
/// `out` (row r at `r · SAMPLE_BLOCK`), with each row's minimum and maximum. `None` (and
/// garbage in `out`) when a σ/2 or τ is not square-safe (zero or within 1e-150..1e150):
/// the caller then takes the general path, which uses `hypot` for those samples.
fn principal_rows(
    isa: Isa,
    ct: &[[f64; LOCATION_BLOCK]],
    dt: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
) -> Option<[(f64, f64); LOCATION_BLOCK]> {
    match isa {
        Isa::Base => principal_rows_lanes::<2>(ct, dt, win, out),
        // SAFETY: `Isa::detect` chose the variant because the CPU has the feature.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { principal_rows_avx2(ct, dt, win, out) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { principal_rows_avx512(ct, dt, win, out) },
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn principal_rows_avx2(
    ct: &[[f64; LOCATION_BLOCK]],
    dt: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
) -> Option<[(f64, f64); LOCATION_BLOCK]> {
    principal_rows_lanes::<4>(ct, dt, win, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn principal_rows_avx512(
    ct: &[[f64; LOCATION_BLOCK]],
    dt: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
) -> Option<[(f64, f64); LOCATION_BLOCK]> {
    principal_rows_lanes::<16>(ct, dt, win, out)
}

/// [`principal_rows`] with `L` samples per row in registers at a time.
#[inline(always)]
fn principal_rows_lanes<const L: usize>(
    ct: &[[f64; LOCATION_BLOCK]],
    dt: &[[f64; LOCATION_BLOCK]],
    win: Window<'_>,
    out: &mut [f64],
) -> Option<[(f64, f64); LOCATION_BLOCK]> {
    let Window { shifted, n, t0, m } = win;
    let whole = m - m % L;
    let mut lo = [[f64::INFINITY; L]; LOCATION_BLOCK];
    let mut hi = [[f64::NEG_INFINITY; L]; LOCATION_BLOCK];
    let mut unsafe_terms = [0u64; L];
    let mut i = 0;
    while i < whole {
        let mut sa = [[0.0f64; L]; LOCATION_BLOCK];
        let mut ta = [[0.0f64; L]; LOCATION_BLOCK];
        for (j, (c, d)) in ct.iter().zip(dt).enumerate() {
            let base = j * n + t0 + i;
            let Some(x) = shifted.get(base..base + L) else {
                break;
            };
            let Ok(x) = <&[f64; L]>::try_from(x) else {
                break;
            };
            let x: [f64; L] = *x;
            for r in 0..LOCATION_BLOCK {
                let (c, d) = (c[r], d[r]);
                for l in 0..L {
                    sa[r][l] += c * x[l];
                    ta[r][l] += d * x[l];
                }
            }
        }
        for r in 0..LOCATION_BLOCK {
            let mut p = [0.0f64; L];
            for l in 0..L {
                let (s, t) = (sa[r][l], ta[r][l]);
                let v = beam_abs_max_principal_fast(s, t);
                p[l] = v;
                unsafe_terms[l] |= u64::from(!beam_square_safe(s, t));
                lo[r][l] = if v < lo[r][l] { v } else { lo[r][l] };
                hi[r][l] = if v > hi[r][l] { v } else { hi[r][l] };
            }
            if let Some(o) = out.get_mut(r * SAMPLE_BLOCK + i..r * SAMPLE_BLOCK + i + L) {
                o.copy_from_slice(&p);
            }
        }
        i += L;
    }
    let mut ranges = [(f64::INFINITY, f64::NEG_INFINITY); LOCATION_BLOCK];
    let mut all_safe = unsafe_terms.iter().all(|&u| u == 0);
    for (r, range) in ranges.iter_mut().enumerate() {
        for l in 0..L {
            range.0 = range.0.min(lo[r][l]);
            range.1 = range.1.max(hi[r][l]);
        }
        for i in whole..m {
            let (mut s, mut t) = (0.0, 0.0);
            for (j, (c, d)) in ct.iter().zip(dt).enumerate() {
                let x = shifted[j * n + t0 + i];
                s += c[r] * x;
                t += d[r] * x;
            }
            let p = beam_abs_max_principal_fast(s, t);
            out[r * SAMPLE_BLOCK + i] = p;
            all_safe &= beam_square_safe(s, t);
            range.0 = range.0.min(p);
            range.1 = range.1.max(p);
        }
    }
    all_safe.then_some(ranges)
}

/// Minimum, maximum (exactly the `f64::min` / `f64::max` fold for finite stresses: a
/// superposed stress is never −0, as a sum that starts from +0.0 cannot give −0 in
/// round-to-nearest, so the order of the comparisons does not matter) and whether every
/// value is finite (`x − x` is 0 for finite x and NaN otherwise).
#[inline(always)]
#[allow(clippy::eq_op)] // `x - x` on purpose: 0 for finite x, NaN otherwise
fn row_stats<const L: usize>(s: &[f64]) -> RowStats {
    let mut lo = [f64::INFINITY; L];
    let mut hi = [f64::NEG_INFINITY; L];
    let mut z = [0.0f64; L];
    let groups = s.chunks_exact(L);
    let rest = groups.remainder();
    for g in groups {
        for (((lo, hi), z), &x) in lo.iter_mut().zip(&mut hi).zip(&mut z).zip(g) {
            *lo = if x < *lo { x } else { *lo };
            *hi = if x > *hi { x } else { *hi };
            *z += x - x;
        }
    }
    let (mut min, mut max, mut zero) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for ((&l, &h), &z) in lo.iter().zip(&hi).zip(&z) {
        min = if l < min { l } else { min };
        max = if h > max { h } else { max };
        zero += z;
    }
    for &x in rest {
        min = if x < min { x } else { min };
        max = if x > max { x } else { max };
        zero += x - x;
    }
    RowStats {
        min,
        max,
        finite: zero == 0.0,
    }
}

/// `sigma[i] = PlaneStress::beam(sigma[i], tau[i]).combined(comb)`, and the running minimum
/// and maximum `(lo, hi)` of the combined values ([`min_max_lanes`]) updated.
fn combine_beam_in_place(
    isa: Isa,
    comb: Combination,
    sigma: &mut [f64],
    tau: &[f64],
    (lo, hi): (f64, f64),
) -> (f64, f64) {
    if comb == Combination::AbsMaxPrincipal {
        return match isa {
            Isa::Base => {
                crate::multiaxial::beam_abs_max_principal_in_place(sigma, tau);
                min_max_lanes(sigma, lo, hi)
            }
            // SAFETY: `Isa::detect` chose the variant because the CPU has the feature.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { beam_principal_avx2(sigma, tau, lo, hi) },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { beam_principal_avx512(sigma, tau, lo, hi) },
        };
    }
    for (s, &t) in sigma.iter_mut().zip(tau) {
        *s = PlaneStress::beam(*s, t).combined(comb);
    }
    min_max_lanes(sigma, lo, hi)
}

/// The beam abs-max principal stress with AVX2 (the same operations, 4 samples per
/// instruction: the same bits), then [`min_max_lanes`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn beam_principal_avx2(sigma: &mut [f64], tau: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    crate::multiaxial::beam_abs_max_principal_in_place(sigma, tau);
    min_max_lanes(sigma, lo, hi)
}

/// As [`beam_principal_avx2`] with AVX-512 (8 samples per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn beam_principal_avx512(sigma: &mut [f64], tau: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    crate::multiaxial::beam_abs_max_principal_in_place(sigma, tau);
    min_max_lanes(sigma, lo, hi)
}

/// Running minimum and maximum as [`min_max`], in eight interleaved lanes merged in lane
/// order (no loop-carried chain; vectorised). Minimum and maximum are exact, so the result is
/// the sequential fold's except for the sign of a zero extreme when both +0 and −0 occur;
/// the lanes are fixed, so it is the same on every machine.
#[inline]
fn min_max_lanes(s: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    const L: usize = 8;
    let mut los = [lo; L];
    let mut his = [hi; L];
    let chunks = s.chunks_exact(L);
    let rest = chunks.remainder();
    for c in chunks {
        for i in 0..L {
            // Compare-and-select (one vector min/max instruction); equal to `f64::min` /
            // `f64::max` except for NaN, which the counter refuses anyway.
            los[i] = if c[i] < los[i] { c[i] } else { los[i] };
            his[i] = if c[i] > his[i] { c[i] } else { his[i] };
        }
    }
    let (mut lo, mut hi) = (los[0], his[0]);
    for i in 1..L {
        lo = lo.min(los[i]);
        hi = hi.max(his[i]);
    }
    min_max(rest, lo, hi)
}

/// Running minimum and maximum (the reference's `f64::min` / `f64::max` fold).
#[inline]
fn min_max(s: &[f64], mut lo: f64, mut hi: f64) -> (f64, f64) {
    for &x in s {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    (lo, hi)
}

/// A sink that passes cycles on one at a time ([`CycleSink::cycles`] not forwarded).
struct OneByOne<'a, S>(&'a mut S);

impl<S: CycleSink> CycleSink for OneByOne<'_, S> {
    fn cycle(&mut self, c: &Cycle) {
        self.0.cycle(c);
    }
}

/// The slow, obviously right reference: for each location the whole stress signal, sample by
/// sample (`s = 0.0; s += c_j (F_j + o_j)` in channel order, then the beam combination),
/// counted whole with [`count_into`] into a clone of its damage accumulator, cycle by cycle
/// ([`CycleSink::cycle`], libm `pow` for every cycle). `loads[j]` is
/// channel j's whole signal.
// Index loops on purpose: the reference reads like the formula.
#[allow(clippy::needless_range_loop)]
pub fn superpose_reference(
    sup: &Superposition,
    damage: &[DamageAccumulator],
    options: RainflowOptions,
    loads: &[&[f64]],
) -> Result<Vec<LocationDamage>, SuperposeError> {
    let n = sup.check_loads(loads)?;
    let ch = sup.channels;
    let mut out = Vec::with_capacity(sup.locations);
    for k in 0..sup.locations {
        let mut acc = match damage.get(k).or(damage.first()) {
            Some(a) => a.clone(),
            None => {
                return Err(SuperposeError::Shape {
                    what: "damage".into(),
                    expected: sup.locations,
                    found: damage.len(),
                });
            }
        };
        let comb = sup.combination_of(k);
        let mut signal = Vec::with_capacity(n);
        for t in 0..n {
            let mut s = 0.0;
            for j in 0..ch {
                s += sup.normal[k * ch + j] * (loads[j][t] + sup.offsets[j]);
            }
            if let (Some(shear), false) = (&sup.shear, comb == Combination::Normal) {
                let mut tau = 0.0;
                for j in 0..ch {
                    tau += shear[k * ch + j] * (loads[j][t] + sup.offsets[j]);
                }
                s = PlaneStress::beam(s, tau).combined(comb);
            }
            signal.push(s);
        }
        // Cycle by cycle into the accumulator (its per-cycle path with libm `pow`, not the
        // batches the kernel uses).
        count_into(&signal, options, &mut OneByOne(&mut acc)).map_err(|source| {
            SuperposeError::Rainflow {
                location: k,
                source,
            }
        })?;
        let (min, max) = min_max(&signal, f64::INFINITY, f64::NEG_INFINITY);
        out.push(LocationDamage {
            damage: acc.report(),
            min,
            max,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::meanstress::MeanStressCorrection;
    use crate::residue::ResidueRule;
    use crate::sn::{BelowKnee, SnCurve, StressMeasure};
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha20Rng;

    /// Random-walk loads [N] (steps of ±`step` uniform), `channels` columns of `n`.
    fn walks(channels: usize, n: usize, step: f64, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        (0..channels)
            .map(|_| {
                let mut x = 0.0;
                (0..n)
                    .map(|_| {
                        x += step * (2.0 * rng.random::<f64>() - 1.0);
                        x
                    })
                    .collect()
            })
            .collect()
    }

    fn random(len: usize, scale: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        (0..len)
            .map(|_| scale * (2.0 * rng.random::<f64>() - 1.0))
            .collect()
    }

    fn accumulators(m: usize) -> Vec<DamageAccumulator> {
        // Different curves and corrections per location (per-location S-N is supported).
        (0..m)
            .map(|k| {
                let below = [
                    BelowKnee::Slope(5.0),
                    BelowKnee::Original,
                    BelowKnee::Haibach,
                ][k % 3];
                let sn = SnCurve::new(StressMeasure::Range, 60e6 + 1e6 * k as f64, 5e6, 3.0, below)
                    .unwrap();
                let ms = if k % 2 == 0 {
                    MeanStressCorrection::None
                } else {
                    MeanStressCorrection::Goodman {
                        ultimate_strength: 2e9,
                    }
                };
                DamageAccumulator::new(sn, ms).unwrap()
            })
            .collect()
    }

    fn opts(h: f64, residue: ResidueRule) -> RainflowOptions {
        RainflowOptions {
            residue,
            hysteresis: h,
            ..RainflowOptions::default()
        }
    }

    fn run_chunked(
        sup: &Superposition,
        acc: &[DamageAccumulator],
        o: RainflowOptions,
        loads: &[Vec<f64>],
        cuts: &[usize],
        parallel: bool,
    ) -> Vec<LocationDamage> {
        let mut md = MultiDamage::new(sup.clone(), acc.to_vec(), o).unwrap();
        md.set_parallel(parallel);
        let n = loads[0].len();
        let mut start = 0;
        for &c in cuts.iter().chain(std::iter::once(&n)) {
            let end = c.clamp(start, n);
            let cols: Vec<&[f64]> = loads.iter().map(|l| &l[start..end]).collect();
            md.push_chunk(&cols).unwrap();
            start = end;
        }
        md.finish()
    }

    fn bits(r: &[LocationDamage]) -> Vec<[u64; 6]> {
        r.iter()
            .map(|l| {
                [
                    l.damage.damage.to_bits(),
                    l.damage.residue_damage.to_bits(),
                    l.damage.cycles.to_bits(),
                    l.damage.residue_share.to_bits(),
                    l.min.to_bits(),
                    l.max.to_bits(),
                ]
            })
            .collect()
    }

    #[test]
    fn val_kernel_equals_slow_reference_bitwise() {
        // 13 locations (3 whole blocks and a partial one) x 7 channels x 5003 samples (not a
        // multiple of the sample block or the lanes), random coefficients and offsets.
        let (m, ch, n) = (13, 7, 5003);
        let loads = walks(ch, n, 1e4, 1);
        let sup = Superposition::new(ch, random(m * ch, 2e3, 2), random(ch, 5e4, 3)).unwrap();
        let acc = accumulators(m);
        for o in [
            opts(0.0, ResidueRule::HalfCycles),
            opts(1e5, ResidueRule::Repeated),
        ] {
            let cols: Vec<&[f64]> = loads.iter().map(|l| &l[..]).collect();
            let want = superpose_reference(&sup, &acc, o, &cols).unwrap();
            assert!(
                want.iter()
                    .all(|l| l.damage.damage > 0.0 && l.damage.cycles > 100.0)
            );
            let got = run_chunked(&sup, &acc, o, &loads, &[1000, 1001, 4000], false);
            assert_eq!(bits(&got), bits(&want));
            let par = run_chunked(&sup, &acc, o, &loads, &[4096], true);
            assert_eq!(bits(&par), bits(&want));
        }
    }

    /// Every instruction set available on this CPU gives the reference's bits.
    #[test]
    fn val_every_vector_width_equals_slow_reference_bitwise() {
        let (m, ch, n) = (9, 5, 3001);
        let loads = walks(ch, n, 1e4, 11);
        let sup = Superposition::new(ch, random(m * ch, 2e3, 12), random(ch, 5e4, 13)).unwrap();
        let acc = accumulators(m);
        let o = opts(0.0, ResidueRule::HalfCycles);
        let cols: Vec<&[f64]> = loads.iter().map(|l| &l[..]).collect();
        let want = superpose_reference(&sup, &acc, o, &cols).unwrap();
        let mut widths = 0;
        for lanes in [2, 4, 8] {
            let mut md = MultiDamage::new(sup.clone(), acc.clone(), o).unwrap();
            if !md.force_lanes(lanes) {
                continue;
            }
            widths += 1;
            for c in (0..n).step_by(1000) {
                let e = (c + 1000).min(n);
                let part: Vec<&[f64]> = loads.iter().map(|l| &l[c..e]).collect();
                md.push_chunk(&part).unwrap();
            }
            assert_eq!(bits(&md.finish()), bits(&want), "{lanes} lanes");
        }
        assert!(widths >= 1);
    }

    #[test]
    fn val_beam_points_equal_slow_reference_bitwise() {
        let (m, ch, n) = (6, 3, 3000);
        let loads = walks(ch, n, 1e4, 4);
        let comb = [
            Combination::AbsMaxPrincipal,
            Combination::SignedVonMises,
            Combination::Normal,
        ];
        let sup = Superposition::new(ch, random(m * ch, 2e3, 5), random(ch, 5e4, 6))
            .unwrap()
            .with_shear(
                random(m * ch, 1e3, 7),
                (0..m).map(|k| comb[k % 3]).collect(),
            )
            .unwrap();
        let acc = accumulators(m);
        let o = opts(0.0, ResidueRule::HalfCycles);
        let cols: Vec<&[f64]> = loads.iter().map(|l| &l[..]).collect();
        let want = superpose_reference(&sup, &acc, o, &cols).unwrap();
        let got = run_chunked(&sup, &acc, o, &loads, &[17, 2000], false);
        assert_eq!(bits(&got), bits(&want));
        // The same bits on every vector width of the stress and combination kernels (rows
        // of one block mixing combined and plain locations).
        for lanes in [2, 4, 8] {
            let mut md = MultiDamage::new(sup.clone(), acc.clone(), o).unwrap();
            if !md.force_lanes(lanes) {
                continue;
            }
            for c in (0..n).step_by(700) {
                let e = (c + 700).min(n);
                let part: Vec<&[f64]> = loads.iter().map(|l| &l[c..e]).collect();
                md.push_chunk(&part).unwrap();
            }
            assert_eq!(bits(&md.finish()), bits(&want), "{lanes} lanes");
        }
        // Combination::Normal with shear is bit for bit the location without shear.
        let plain = Superposition::new(ch, random(m * ch, 2e3, 5), random(ch, 5e4, 6)).unwrap();
        let p = superpose_reference(&plain, &acc, o, &cols).unwrap();
        assert_eq!(bits(&got[2..3]), bits(&p[2..3]));
        // Abs-max principal differs from the normal stress where there is shear.
        assert_ne!(got[0].damage.damage, p[0].damage.damage);
    }

    /// Blocks whose rows are all abs-max principal take the fused kernel: the reference's
    /// bits on every vector width, also when a block holds stresses that are not
    /// square-safe (tiny but non-zero: the general path with `hypot` for that window).
    #[test]
    fn val_fused_principal_blocks_equal_slow_reference_bitwise() {
        let (m, ch, n) = (9, 4, 2500);
        let loads = walks(ch, n, 1e4, 21);
        let mut normal = random(m * ch, 2e3, 22);
        // Location 5: σ coefficients so small that σ/2 leaves the square-safe range.
        for c in &mut normal[5 * ch..6 * ch] {
            *c *= 1e-158;
        }
        let sup = Superposition::new(ch, normal, random(ch, 5e4, 23))
            .unwrap()
            .with_shear(
                random(m * ch, 1e3, 24),
                vec![Combination::AbsMaxPrincipal; m],
            )
            .unwrap();
        let acc = accumulators(m);
        let o = opts(0.0, ResidueRule::HalfCycles);
        let cols: Vec<&[f64]> = loads.iter().map(|l| &l[..]).collect();
        let want = superpose_reference(&sup, &acc, o, &cols).unwrap();
        assert!(want.iter().all(|l| l.damage.cycles > 100.0));
        for lanes in [2, 4, 8] {
            let mut md = MultiDamage::new(sup.clone(), acc.clone(), o).unwrap();
            if !md.force_lanes(lanes) {
                continue;
            }
            for c in (0..n).step_by(1100) {
                let e = (c + 1100).min(n);
                let part: Vec<&[f64]> = loads.iter().map(|l| &l[c..e]).collect();
                md.push_chunk(&part).unwrap();
            }
            assert_eq!(bits(&md.finish()), bits(&want), "{lanes} lanes");
        }
        let got = run_chunked(&sup, &acc, o, &loads, &[4096], true);
        assert_eq!(bits(&got), bits(&want));
    }

    #[test]
    fn bad_input_names_what_and_where() {
        let e = Superposition::new(2, vec![1.0; 5], vec![0.0; 2]).unwrap_err();
        assert!(matches!(e, SuperposeError::Shape { ref what, .. } if what == "coefficients"));
        let e = Superposition::new(2, vec![1.0, f64::NAN], vec![0.0; 2]).unwrap_err();
        assert!(matches!(
            e,
            SuperposeError::NonFinite {
                what: "coefficients",
                index: 1,
                ..
            }
        ));
        let sup = Superposition::new(2, vec![1.0; 4], vec![0.0; 2]).unwrap();
        let acc = accumulators(1);
        assert!(
            MultiDamage::new(sup.clone(), accumulators(3), RainflowOptions::default()).is_err()
        );
        let mut md = MultiDamage::new(sup, acc, RainflowOptions::default()).unwrap();
        md.push_chunk(&[&[0.0, 1.0], &[0.0, 1.0]]).unwrap();
        let e = md.push_chunk(&[&[0.0, 1.0], &[0.0]]).unwrap_err();
        assert!(matches!(e, SuperposeError::Shape { ref what, .. } if what == "loads[1]"));
        let e = md
            .push_chunk(&[&[0.0, 1.0], &[0.0, f64::INFINITY]])
            .unwrap_err();
        assert_eq!(
            e,
            SuperposeError::Load {
                channel: 1,
                sample: 3,
                value: f64::INFINITY
            }
        );
        // Overflow of the superposed stress is an error naming the location.
        let e = md
            .push_chunk(&[&[f64::MAX, 1.0], &[f64::MAX, 1.0]])
            .unwrap_err();
        assert!(matches!(e, SuperposeError::Rainflow { location: 0, .. }));
        assert!(Superposition::new(0, vec![], vec![]).unwrap().locations() == 0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn chunked_equals_whole_bitwise(
            seed in 0u64..1000,
            m in 1usize..10,
            ch in 1usize..9,
            n in 0usize..3000,
            cuts in proptest::collection::vec(0usize..3000, 0..6),
            h in prop_oneof![Just(0.0), Just(3e4)],
        ) {
            let loads = walks(ch, n, 1e4, seed);
            let sup = Superposition::new(ch, random(m * ch, 2e3, seed + 1), random(ch, 5e4, seed + 2)).unwrap();
            let acc = accumulators(m);
            let o = opts(h, ResidueRule::HalfCycles);
            let mut cuts = cuts;
            cuts.sort_unstable();
            let whole = run_chunked(&sup, &acc, o, &loads, &[], false);
            let chunked = run_chunked(&sup, &acc, o, &loads, &cuts, true);
            prop_assert_eq!(bits(&chunked), bits(&whole));
        }
    }
}
