//! Fatigue analysis of load or stress histories: turning points, exact streaming rainflow
//! counting (ASTM E1049-85 three-point and four-point), residue rules, range–mean and
//! from–to matrices, S-N curves, mean-stress corrections, Palmgren–Miner damage and
//! damage-equivalent loads.
//!
//! The crate is generic: a *signal* is a sequence of `f64` samples in any unit (a stress in
//! Pa, a force in N, a strain); nothing here knows what produced it.
//!
//! The chain follows the usual fatigue workflow:
//!
//! ```text
//! samples ──turning──▶ reversals ──rainflow──▶ cycles ──▶ CycleSink
//!                                                         ├─ Vec<Cycle>            (keep all)
//!                                                         ├─ CycleCounter          (counts)
//!                                                         ├─ PseudoDamage          (Σ n ΔS^k)
//!                                                         ├─ RangeMeanMatrix / FromToMatrix
//!                                                         └─ DamageAccumulator     (mean stress → S-N → Miner)
//! ```
//!
//! ```
//! use fatigue::{Rainflow, ResidueRule, Cycle, PseudoDamage};
//! // ASTM E1049-85 Fig. 6 history, pushed in two chunks.
//! let mut rf = Rainflow::new(ResidueRule::HalfCycles);
//! let mut sink = (Vec::<Cycle>::new(), PseudoDamage::new(3.0)?);
//! rf.push(&[-2.0, 1.0, -3.0, 5.0, -1.0], &mut sink)?;
//! rf.push(&[3.0, -4.0, 4.0, -2.0], &mut sink)?;
//! let summary = rf.finish(&mut sink);
//! let (cycles, pseudo) = sink;
//! let ranges: Vec<(f64, f64)> = cycles.iter().map(|c| (c.range, c.count)).collect();
//! assert_eq!(ranges, [(3.0, 0.5), (4.0, 0.5), (4.0, 1.0), (8.0, 0.5), (9.0, 0.5), (8.0, 0.5), (6.0, 0.5)]);
//! assert_eq!(summary.count, 4.0);
//! assert_eq!(pseudo.total, 0.5 * 27.0 + 1.5 * 64.0 + 0.5 * 216.0 + 512.0 + 0.5 * 729.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Conventions
//!
//! * **Range versus amplitude.** A cycle's [`Cycle::range`] is the full range
//!   ΔS = S_max − S_min; the amplitude is S_a = ΔS / 2. Matrices, pseudo damage and
//!   equivalent loads use ranges. Mean-stress corrections work on amplitudes. An
//!   [`SnCurve`] declares which of the two its stresses are ([`StressMeasure`]) and converts.
//! * **Units.** Signal values are in the signal's own unit ("signal unit" in the docs); the
//!   S-N curve, strengths and mean-stress corrections are stated in Pa and expect a stress
//!   signal in Pa. Lives and counts are in cycles; damage is dimensionless (failure at 1).
//! * **Counts.** A full cycle has count 1.0, a half cycle 0.5.
//! * **Indices.** [`Cycle::start`] and [`Cycle::end`] are the sample indices of the cycle's
//!   two reversals in the original signal, counted from the first sample of the first chunk
//!   (global across chunks). A plateau's reversal is its last sample (the first sample for a
//!   signal that starts on a plateau). See [`turning`].
//! * **Order.** Cycles are emitted in the order they are counted; with the three-point
//!   method and half-cycle residue this is exactly the order of the Python `rainflow`
//!   package (3.2.0).
//! * **Exactness.** No binning: ranges and means are computed from the reversal values as
//!   `|a − b|` and `0.5 (a + b)`, bit-identical to the Python `rainflow` package. Only the
//!   matrices bin, with the edges you give.
//! * **Streaming.** [`Rainflow::push`] takes chunks of any size; the residue is carried, so
//!   chunked counting equals whole counting (values, indices and order). Memory is bounded
//!   by the residue, not by the signal length.
//! * **Differences from the Python `rainflow` package** (both deliberate, tested): a signal
//!   of exactly two different samples gives one half cycle (the package gives none because
//!   its reversal iterator drops the last point of a two-sample series), and a constant
//!   signal gives no cycle (the package gives one half cycle of range 0 for three or more
//!   equal samples; it does no damage either way). For a single sample the package yields no
//!   reversal and we yield one (no cycle either way).
//! * **Errors.** NaN or infinite samples are an error ([`RainflowError::NonFinite`]); empty
//!   and constant signals are not (no cycles, zero damage). Invalid parameters give a
//!   [`ParamError`] naming the key (`sn.slope`, `mean_stress.ultimate_strength`, ...), which a
//!   caller prefixes with its own key path ([`ParamError::with_prefix`]). Nothing panics.
//!
//! # Glossary
//!
//! | symbol | code | meaning |
//! |---|---|---|
//! | ΔS | `range` | stress range of a cycle, S_max − S_min |
//! | S_a | `amplitude`, `s_a` | stress amplitude, ΔS / 2 |
//! | S_m | `mean`, `s_m` | mean stress, (S_max + S_min) / 2 |
//! | S_max, S_min | `max()`, `min()` | upper and lower stress of a cycle |
//! | R | `ratio()` | stress ratio S_min / S_max |
//! | S_ar | `equivalent_amplitude` | equivalent fully reversed (R = −1) amplitude |
//! | n | `count` | applied cycles (1 or ½ per rainflow cycle) |
//! | N | `cycles_to_failure` | cycles to failure at a stress (from the S-N curve) |
//! | S_D, N_D | `knee_stress`, `knee_cycles` | S-N knee point (endurance limit for Miner original) |
//! | k | `slope` | S-N slope above the knee, N ∝ S^(−k) |
//! | k₂ | `slope_below_knee` | S-N slope below the knee (Haibach: 2k − 1) |
//! | S_L | `cutoff` | cut-off stress, no damage below |
//! | R_m, R_e | `ultimate_strength`, `yield_strength` | tensile and yield strength |
//! | M | `sensitivity` | FKM mean-stress sensitivity |
//! | D | `damage` | Miner damage Σ n/N |
//! | P | `PseudoDamage::total` | pseudo damage Σ n ΔS^k |
//! | ΔS_eq | `equivalent_range` | damage-equivalent range for N_ref cycles |
//! | h | `hysteresis` | hysteresis gate: reversal ranges ≤ h are filtered |

mod cycle;
pub mod damage;
pub mod detail;
pub mod equivalent;
mod error;
pub mod matrix;
pub mod meanstress;
pub mod multiaxial;
mod powi;
pub mod rainflow;
pub mod reference;
pub mod residue;
pub mod screen;
pub mod sn;
pub mod superpose;
pub mod turning;

pub use cycle::{Cycle, CycleCounter, CycleSink, FnSink, NullSink};
pub use damage::{DamageAccumulator, DamageReport, miner_sum};
pub use equivalent::{PseudoDamage, equivalent_range, pseudo_damage};
pub use error::{ParamError, RainflowError};
pub use matrix::{BinEdges, FromToMatrix, RangeHistogram, RangeMeanMatrix};
pub use meanstress::{FkmRegion, MeanStressCorrection, fkm_region, fkm_sensitivity_steel};
pub use rainflow::{Method, Rainflow, RainflowOptions, Summary, count_into, rainflow};
pub use residue::ResidueRule;
pub use sn::{BelowKnee, SnCurve, StressMeasure, haibach_slope};
pub use superpose::{
    Envelope, LocationDamage, MultiDamage, StressEnvelopes, SuperposeError, Superposition,
};
pub use turning::{Reversal, TurningPoints, reversals};
