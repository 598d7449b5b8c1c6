//! Road excitation for haulsim (docs/model.md §1): ISO 8608 random tracks synthesized by FFT with
//! a target left/right coherence, deterministic long-waved bosses, and the six wheel inputs
//! of a three-axle truck with exact axle delays and tire grounding angles.
//!
//! ```
//! use road::{AxleLayout, Road, RoadParams, Track, WheelInputStream};
//! let params = RoadParams { length: 300.0, ..RoadParams::default() };
//! let road = Road::generate(&params)?; // in memory, with the grid for output
//! let (q, dq_dx) = road.eval(Track::Left, 12.34); // random + bosses [m], [-]
//! assert!(q.abs() < 0.2 && dq_dx.is_finite());
//! // the six wheel inputs, streamed with bounded memory
//! let mut wheels = WheelInputStream::new(&params, 2.78, 100.0, AxleLayout::default())?;
//! let mut samples = 0;
//! while let Some(chunk) = wheels.next_chunk(4096) {
//!     samples += chunk.len(); // chunk.q[i][w]: wheel w + 1 at t = chunk.t[i]
//! }
//! assert_eq!(samples, wheels.n_samples());
//! # Ok::<(), road::RoadError>(())
//! ```
//!
//! # Conventions
//!
//! - **Units**: SI throughout; spatial frequency n in cycles/m (the angular convention
//!   Omega = 2 pi n rad/m only appears in [`PsdConvention`] and the conversion helpers).
//! - **PSD**: one-sided displacement density `Gd(n)` [m^3] — the variance of a track is
//!   `∫ Gd(n) dn` over n >= 0. ISO 8608 proper: `Gd(n) = Gd(n0) (n/n0)^-w`, n0 = 0.1
//!   cycles/m, class geometric means A = 16e-6 ... H = 262144e-6 m^3, w = 2, zero outside
//!   the band `[n_min, n_max]`. The angular convention `Phi(Omega) = Gd(n) / (2 pi)` with
//!   Omega0 = 1 rad/m has A = 1e-6 ... m^3.
//! - **Coherence**: magnitude-squared, `gamma = |G_LR|^2 / (G_LL G_RR)` (what
//!   `scipy.signal.coherence` and MATLAB `mscohere` estimate).
//! - **Axes**: x along the road, forward (the truck drives towards +x); q vertical, up
//!   positive; slopes dq/dx dimensionless.
//! - **Wheels**: 1 front-left, 2 front-right, 3 middle-left, 4 middle-right, 5 rear-left,
//!   6 rear-right (array index = wheel - 1); odd wheels run on the left track.
//!
//! # Model
//!
//! - **Synthesis** ([`synth`]): a track is the Fourier series of one inverse real FFT (the
//!   paper's Eq. 2 summed over all bins with Hermitian symmetry). Bin k's amplitude A_k
//!   satisfies `A_k^2/2 = ∫ Gd` over its cell `[n_k - dn/2, n_k + dn/2] ∩ band` in closed
//!   form, so the variance over a period is exactly the represented band integral. A grid of
//!   length L cannot hold wavelengths longer than about 2 L (the cell of the mean): for the
//!   default 3000 m road nothing is lost, for a 30 m road about 70 % of the class-B variance
//!   is ([`Road::represented_variance`]). The slope is exact: a second inverse FFT of the
//!   spectrum times `j 2 pi n`.
//! - **Right track**: the left's amplitudes and phases `phi_R = phi_L + theta`, theta uniform
//!   in `[-beta, beta]`, `sin(beta)/beta = sqrt(gamma(n))`, so both tracks keep the exact
//!   amplitude spectrum and the expected coherence is gamma. [`CoherenceModel::PaperEq4`]
//!   implements the paper's angle mixing literally, for comparison.
//! - **Between grid points** the random profile is a cubic Hermite interpolant of the node
//!   values and exact node slopes. For a sinusoid of wavenumber n on a grid h its value error
//!   is at most `(2 pi n h)^4 / 384` of the amplitude and its slope error at most
//!   `sqrt(3)/216 (2 pi n h)^3` of the slope amplitude: at the shortest wavelength 0.70 m
//!   (1.422 cycles/m) with h = 0.05 m, 1.0e-4 and 7.1e-4. Over the whole profile
//!   `|error| <= h^4 / 384 sum_k A_k (2 pi n_k)^4`
//!   ([`reference::FourierSeries::fourth_derivative_bound`]).
//!   The bosses are evaluated analytically.
//! - **Wheel inputs are evaluated incrementally** ([`WheelInputStream`]): the truck only moves
//!   forward, so each of the nine evaluation points (per axle the wheel centre and both ends
//!   of the contact patch) keeps its grid cell with the cell's two nodes, every grid node is
//!   computed once (in order, tile by tile, crossfades included) into a ring holding the
//!   truck's span, and each track's next boss is tracked; no per-sample tile lookup, `floor`
//!   or libm call (the optional grounding angles aside, [`WheelInputStream::with_angles`]).
//!   The arithmetic per point is that of [`Road::eval`], so the stream equals the in-memory
//!   road bit for bit (`regress_wheel_input_bits` pins the bits of the per-sample evaluation
//!   it replaced).
//! - **Measured profiles** ([`MeasuredProfile`], [`RoadSource::Profile`]): sampled tracks
//!   `x_m, left_m, right_m` interpolated by the not-a-knot cubic spline (default) or PCHIP,
//!   with slopes that are the interpolant's exact derivative, optionally with the bosses and
//!   the random roughness superposed; streamed the same incremental way (docs/roads.md).
//! - **Long roads** are tiles of independent realizations joined by a constant-power
//!   crossfade much longer than the longest wavelength ([`tiles`]); a road that fits in one
//!   tile is a single FFT of exactly its length.
//! - **Reproducibility**: a seed determines the output bit for bit. Tile t draws from
//!   `ChaCha20Rng::seed_from_u64(seed)` on stream t, two uniform numbers per in-band bin in
//!   increasing frequency (the left phase, then the right's offset), so the left track does
//!   not depend on the coherence model; phases and the real-FFT split use an
//!   arithmetic-only `(cos, sin)` ([`special::sincos_turns`]); the FFT is rustfft's scalar
//!   planner ([`fft`]), whose code path depends on the length only — realfft and rustfft's
//!   default planner choose AVX/SSE/NEON kernels at run time, which round differently
//!   (about 1e-12) from CPU to CPU; nothing depends on threads. What remains
//!   platform-dependent is libm in one-off tables: the coherence table (`powf`, `exp`,
//!   `sin`, `cos`), the amplitudes when w != 2 (`powf`, `exp_m1`, `ln_1p`; w = 2 uses
//!   arithmetic and `sqrt` only) and rustfft's twiddle factors (`sin`, `cos`).
//!   `regress_default_road_bits` pins the default road's bits.
//! - **The paper's Eq. 4** ([`CoherenceModel::PaperEq4`]) is offered for comparison only:
//!   besides a coherence far below its target (0.089 instead of 0.5), its non-uniform phases
//!   put a deterministic dip of about 6 cm into the right track at the origin of the
//!   realization on a 3000 m road and leave the rest of the right track 15 % below Gd in
//!   mid band.

#![warn(missing_docs)]

pub mod boss;
pub mod coherence;
pub mod error;
pub mod fft;
pub mod profile;
pub mod psd;
pub mod reference;
pub mod road;
pub mod source;
pub mod special;
pub mod synth;
pub mod tiles;
pub mod wheels;

pub use boss::{BossLayout, BossParams, PlacedBoss};
pub use coherence::CoherenceModel;
pub use error::RoadError;
pub use profile::{MeasuredProfile, ProfileInterpolation};
pub use psd::{IsoPsd, PsdConvention, RoadClass};
pub use road::{GridRow, Road, RoadGrid, RoadGridStream, RoadParams};
pub use source::{ProfileRoad, RoadSource, SourceGridStream, SourceRoad};
pub use tiles::Tiling;
pub use wheels::{AxleLayout, WheelChunk, WheelInputStream, run_extent};

/// One of the two wheel tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Track {
    /// Left track (odd wheels 1, 3, 5).
    Left,
    /// Right track (even wheels 2, 4, 6).
    Right,
}
