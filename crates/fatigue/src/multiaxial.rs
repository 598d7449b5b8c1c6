//! Stress combination: a multiaxial stress history reduced to one signed scalar per sample,
//! ready for rainflow counting, the way FE fatigue post-processors do it.
//!
//! The input at a recovery point is, per sample, one of
//!
//! * a plane (surface) stress state [`PlaneStress`] `(σxx, σyy, τxy)` in the surface's own
//!   axes — a shell or solid surface node, where the out-of-plane stresses vanish;
//! * a beam recovery point `(σ, τ)` — the normal stress along the member axis and the shear
//!   stress at the same point ([`PlaneStress::beam`], i.e. `σyy = 0`);
//! * a full symmetric tensor [`StressTensor`] `(σxx, σyy, σzz, τxy, τyz, τzx)`.
//!
//! and the [`Combination`] turns it into the scalar that is counted:
//!
//! | combination | scalar | |
//! |---|---|---|
//! | [`Combination::AbsMaxPrincipal`] (default) | the principal stress of largest magnitude, with its sign | the usual default of FE fatigue codes |
//! | [`Combination::SignedVonMises`] | von Mises stress with the sign of the abs-max principal | |
//! | [`Combination::Normal`] | `σxx` (the beam's normal stress) | uniaxial assessment |
//!
//! **Critical plane** ([`CriticalPlane`], [`CriticalPlaneDamage`]): the normal stress
//! `σn(θ) = σxx cos²θ + σyy sin²θ + 2 τxy sinθ cosθ` on planes normal to the surface at angles
//! `θ = 0, Δθ, 2Δθ, … < 180°` (10° by default) is counted and damaged plane by plane; the
//! plane with the largest damage is the result. Unlike the scalar combinations this keeps the
//! sign changes of a rotating principal direction (for example alternating pure shear, which
//! the abs-max principal rectifies).
//!
//! Everything is streaming: chunks of samples in, chunks of scalars out, into buffers the
//! caller owns; nothing allocates per sample.
//!
//! # Conventions
//!
//! * Stresses in Pa (any consistent unit works), tension positive.
//! * Principal stresses of a plane stress state include the out-of-plane principal 0; it never
//!   is the abs-max principal unless the whole state is zero.
//! * **Ties.** When the largest and the smallest principal stress have equal magnitude and
//!   opposite signs (pure shear), the abs-max principal is the **positive** one: the sign is
//!   that of `σmax + σmin`, with 0 counted positive, as in pyLife 2.3.1
//!   (`pylife.stress.equistress`). In a real history an exact tie is rare and rounding decides.
//! * Signed von Mises is 0 when the abs-max principal is 0 (then the state is zero).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::damage::{DamageAccumulator, DamageReport};
use crate::error::{ParamError, RainflowError};
use crate::meanstress::MeanStressCorrection;
use crate::rainflow::{Rainflow, RainflowOptions};
use crate::sn::SnCurve;

/// Errors of the stress combination.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MultiaxialError {
    /// Two slices that must have the same length do not.
    #[error("`{argument}` has {found} samples, expected {expected} (the length of the input)")]
    Length {
        /// Name of the offending argument.
        argument: &'static str,
        /// The required length.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// An invalid parameter.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Cycle counting rejected a per-plane history (a non-finite sample).
    #[error(transparent)]
    Rainflow(#[from] RainflowError),
}

/// A plane stress state [Pa]: the normal stresses `σxx`, `σyy` and the shear stress `τxy`
/// in the plane (the surface), all out-of-plane components zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlaneStress {
    /// Normal stress σxx \[Pa\].
    pub sxx: f64,
    /// Normal stress σyy \[Pa\].
    pub syy: f64,
    /// Shear stress τxy \[Pa\].
    pub sxy: f64,
}

/// A symmetric stress tensor [Pa].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StressTensor {
    /// σxx \[Pa\].
    pub xx: f64,
    /// σyy \[Pa\].
    pub yy: f64,
    /// σzz \[Pa\].
    pub zz: f64,
    /// τxy \[Pa\].
    pub xy: f64,
    /// τyz \[Pa\].
    pub yz: f64,
    /// τzx \[Pa\].
    pub zx: f64,
}

/// How a stress state becomes the scalar that is counted (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combination {
    /// The principal stress of largest magnitude, signed.
    #[default]
    AbsMaxPrincipal,
    /// The von Mises stress, signed like the abs-max principal.
    SignedVonMises,
    /// The normal stress σxx only (a beam's axial-plus-bending stress).
    Normal,
}

/// A stress state that can be combined into a scalar.
pub trait StressState: Copy {
    /// The principal stress of largest magnitude, with its sign \[Pa\] (positive on a tie).
    fn abs_max_principal(&self) -> f64;
    /// The von Mises equivalent stress (≥ 0) \[Pa\].
    fn von_mises(&self) -> f64;
    /// The normal stress σxx \[Pa\].
    fn normal(&self) -> f64;

    /// The von Mises stress with the sign of the abs-max principal (0 for a zero state) \[Pa\].
    #[inline]
    fn signed_von_mises(&self) -> f64 {
        let p = self.abs_max_principal();
        if p > 0.0 {
            self.von_mises()
        } else if p < 0.0 {
            -self.von_mises()
        } else {
            0.0
        }
    }

    /// The scalar of `combination` \[Pa\].
    #[inline]
    fn combined(&self, combination: Combination) -> f64 {
        match combination {
            Combination::AbsMaxPrincipal => self.abs_max_principal(),
            Combination::SignedVonMises => self.signed_von_mises(),
            Combination::Normal => self.normal(),
        }
    }
}

/// Magnitudes whose squares (and the sum of two of them) stay finite and normal:
/// `(1e-150, 1e150)`, or zero \[Pa\]. Stresses of structures lie far inside.
pub const SQUARE_SAFE: (f64, f64) = (1e-150, 1e150);

/// Whether `x` is zero or its magnitude lies in [`SQUARE_SAFE`].
#[inline(always)]
pub(crate) fn square_safe(x: f64) -> bool {
    let a = x.abs();
    // `|` and `&` (not `||`, `&&`): no branch, so loops over it vectorise.
    (a == 0.0) | ((a > SQUARE_SAFE.0) & (a < SQUARE_SAFE.1))
}

/// `√(d² + t²)`: directly when both are [`square_safe`], else `d.hypot(t)`.
#[inline(always)]
pub(crate) fn radius_of(d: f64, t: f64) -> f64 {
    if square_safe(d) && square_safe(t) {
        (d * d + t * t).sqrt()
    } else {
        d.hypot(t)
    }
}

/// Whether the beam state `(sigma, tau)` takes the direct formula of
/// [`beam_abs_max_principal_fast`]: σ/2 and τ both [`square_safe`].
#[inline(always)]
pub(crate) fn beam_square_safe(sigma: f64, tau: f64) -> bool {
    square_safe(0.5 * sigma) & square_safe(tau)
}

/// The abs-max principal stress of the beam state `(sigma, tau)` by the terms of
/// `abs_max_principal` with syy = 0 (c = σ/2, d = σ/2, r = √(d² + τ²), c ± r): bit for bit
/// `PlaneStress::beam(sigma, tau).abs_max_principal()` where [`beam_square_safe`] holds.
/// Never −0 there (c is +0 only for σ = ±0, and then c + r ≥ +0).
#[inline(always)]
pub(crate) fn beam_abs_max_principal_fast(sigma: f64, tau: f64) -> f64 {
    let c = 0.5 * (sigma + 0.0);
    let d = 0.5 * (sigma - 0.0);
    let r = (d * d + tau * tau).sqrt();
    if c >= 0.0 { c + r } else { c - r }
}

/// `sigma[i]` ← the abs-max principal stress of the beam state `(sigma[i], tau[i])`, bit
/// for bit `PlaneStress::beam(sigma[i], tau[i]).abs_max_principal()`; when every value is
/// [`beam_square_safe`] (always, for real stresses) by a loop without branches or calls,
/// which the compiler vectorises.
#[inline(always)]
pub(crate) fn beam_abs_max_principal_in_place(sigma: &mut [f64], tau: &[f64]) {
    let mut unsafe_terms = 0u64;
    for (&s, &t) in sigma.iter().zip(tau.iter()) {
        unsafe_terms |= u64::from(!beam_square_safe(s, t));
    }
    if unsafe_terms == 0 {
        for (s, &t) in sigma.iter_mut().zip(tau) {
            *s = beam_abs_max_principal_fast(*s, t);
        }
    } else {
        for (s, &t) in sigma.iter_mut().zip(tau) {
            *s = PlaneStress::beam(*s, t).abs_max_principal();
        }
    }
}

impl PlaneStress {
    /// A plane stress state from its components \[Pa\].
    pub const fn new(sxx: f64, syy: f64, sxy: f64) -> Self {
        Self { sxx, syy, sxy }
    }

    /// A beam recovery point: normal stress `sigma` along the member axis and shear stress
    /// `tau` at the same point \[Pa\] (`σyy = 0`).
    pub const fn beam(sigma: f64, tau: f64) -> Self {
        Self {
            sxx: sigma,
            syy: 0.0,
            sxy: tau,
        }
    }

    /// The in-plane principal stresses `(σ1, σ2)`, `σ1 ≥ σ2` \[Pa\].
    #[inline]
    pub fn principal(&self) -> (f64, f64) {
        let c = 0.5 * (self.sxx + self.syy);
        let r = self.radius();
        (c + r, c - r)
    }

    /// Mohr's circle radius, the in-plane maximum shear stress `√(((σxx−σyy)/2)² + τxy²)` \[Pa\].
    ///
    /// `√(d² + τ²)` directly (within 1.5 ulp, and a few times faster than `hypot`, which the
    /// kernels call for every sample of every recovery point) when both terms lie in
    /// [`SQUARE_SAFE`] (their squares and the sum neither overflow nor leave the normal
    /// range); `hypot` otherwise.
    #[inline]
    pub fn radius(&self) -> f64 {
        radius_of(0.5 * (self.sxx - self.syy), self.sxy)
    }

    /// Normal stress on the plane whose normal makes the angle `theta` \[rad\] with the x axis:
    /// `σxx cos²θ + σyy sin²θ + 2 τxy sinθ cosθ` \[Pa\].
    #[inline]
    pub fn normal_at(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        self.sxx * c * c + self.syy * s * s + 2.0 * self.sxy * s * c
    }

    /// The same state in axes rotated by `theta` \[rad\] (counter-clockwise): the components
    /// on the planes with normals at θ and θ + 90° \[Pa\].
    pub fn rotated(&self, theta: f64) -> PlaneStress {
        let (s, c) = theta.sin_cos();
        let (s2, c2) = (2.0 * s * c, c * c - s * s);
        let m = 0.5 * (self.sxx + self.syy);
        let d = 0.5 * (self.sxx - self.syy);
        PlaneStress {
            sxx: m + d * c2 + self.sxy * s2,
            syy: m - d * c2 - self.sxy * s2,
            sxy: -d * s2 + self.sxy * c2,
        }
    }
}

impl StressState for PlaneStress {
    #[inline]
    fn abs_max_principal(&self) -> f64 {
        // σ1 ≥ σ2, and |σ1| ≥ |σ2| exactly when σ1 + σ2 = 2c ≥ 0 (the third principal, 0,
        // never has a larger magnitude).
        let c = 0.5 * (self.sxx + self.syy);
        let r = self.radius();
        if c >= 0.0 { c + r } else { c - r }
    }

    #[inline]
    fn von_mises(&self) -> f64 {
        let (x, y, t) = (self.sxx, self.syy, self.sxy);
        (x * x - x * y + y * y + 3.0 * t * t).max(0.0).sqrt()
    }

    #[inline]
    fn normal(&self) -> f64 {
        self.sxx
    }
}

impl From<PlaneStress> for StressTensor {
    fn from(p: PlaneStress) -> Self {
        StressTensor {
            xx: p.sxx,
            yy: p.syy,
            xy: p.sxy,
            ..StressTensor::default()
        }
    }
}

impl StressTensor {
    /// The principal stresses, descending `σ1 ≥ σ2 ≥ σ3` \[Pa\].
    ///
    /// Cyclic Jacobi rotations on the 3×3 matrix (no allocation): accurate to a few ulps of
    /// the tensor's norm, also for repeated principal stresses (where the closed-form cubic
    /// solution loses half of its digits).
    pub fn principal(&self) -> [f64; 3] {
        let mut a = [
            [self.xx, self.xy, self.zx],
            [self.xy, self.yy, self.yz],
            [self.zx, self.yz, self.zz],
        ];
        for _sweep in 0..16 {
            let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
            let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
            if off <= f64::EPSILON * f64::EPSILON * diag * 1e-4 || off == 0.0 {
                break;
            }
            for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
                let apq = a[p][q];
                if apq == 0.0 {
                    continue;
                }
                // Rotation that zeroes a[p][q] (Golub & Van Loan, Alg. 8.4.1).
                let tau = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = if tau >= 0.0 {
                    1.0 / (tau + (1.0 + tau * tau).sqrt())
                } else {
                    -1.0 / (-tau + (1.0 + tau * tau).sqrt())
                };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                for row in &mut a {
                    let (kp, kq) = (row[p], row[q]);
                    row[p] = c * kp - s * kq;
                    row[q] = s * kp + c * kq;
                }
                let (rp, rq) = (a[p], a[q]);
                a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
                a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
            }
        }
        let mut e = [a[0][0], a[1][1], a[2][2]];
        e.sort_by(|x, y| y.total_cmp(x));
        e
    }
}

impl StressState for StressTensor {
    #[inline]
    fn abs_max_principal(&self) -> f64 {
        let [s1, _, s3] = self.principal();
        if s1 + s3 >= 0.0 { s1 } else { s3 }
    }

    #[inline]
    fn von_mises(&self) -> f64 {
        let d1 = self.xx - self.yy;
        let d2 = self.yy - self.zz;
        let d3 = self.zz - self.xx;
        let sh = self.xy * self.xy + self.yz * self.yz + self.zx * self.zx;
        (0.5 * (d1 * d1 + d2 * d2 + d3 * d3) + 3.0 * sh)
            .max(0.0)
            .sqrt()
    }

    #[inline]
    fn normal(&self) -> f64 {
        self.xx
    }
}

fn check_len(argument: &'static str, expected: usize, found: usize) -> Result<(), MultiaxialError> {
    if expected == found {
        Ok(())
    } else {
        Err(MultiaxialError::Length {
            argument,
            expected,
            found,
        })
    }
}

/// Combines a chunk of stress states into scalars: `out[i] = input[i].combined(c)` \[Pa\].
/// `out` must have the length of `input`.
pub fn combine<S: StressState>(
    combination: Combination,
    input: &[S],
    out: &mut [f64],
) -> Result<(), MultiaxialError> {
    check_len("out", input.len(), out.len())?;
    match combination {
        Combination::AbsMaxPrincipal => {
            for (o, s) in out.iter_mut().zip(input) {
                *o = s.abs_max_principal();
            }
        }
        Combination::SignedVonMises => {
            for (o, s) in out.iter_mut().zip(input) {
                *o = s.signed_von_mises();
            }
        }
        Combination::Normal => {
            for (o, s) in out.iter_mut().zip(input) {
                *o = s.normal();
            }
        }
    }
    Ok(())
}

/// [`combine`] for plane stress given as three component slices (structure of arrays, as
/// unit-load superposition produces them) \[Pa\]. All slices must have the length of `sxx`.
pub fn combine_components(
    combination: Combination,
    sxx: &[f64],
    syy: &[f64],
    sxy: &[f64],
    out: &mut [f64],
) -> Result<(), MultiaxialError> {
    let n = sxx.len();
    check_len("syy", n, syy.len())?;
    check_len("sxy", n, sxy.len())?;
    check_len("out", n, out.len())?;
    for i in 0..n {
        out[i] = PlaneStress::new(sxx[i], syy[i], sxy[i]).combined(combination);
    }
    Ok(())
}

/// [`combine`] for beam recovery points given as normal and shear stress slices \[Pa\].
pub fn combine_beam(
    combination: Combination,
    sigma: &[f64],
    tau: &[f64],
    out: &mut [f64],
) -> Result<(), MultiaxialError> {
    let n = sigma.len();
    check_len("tau", n, tau.len())?;
    check_len("out", n, out.len())?;
    for i in 0..n {
        out[i] = PlaneStress::beam(sigma[i], tau[i]).combined(combination);
    }
    Ok(())
}

/// The planes of a critical-plane search in the surface: normals at
/// `θ_k = k·Δθ`, `k = 0 … n−1`, `n = 180° / Δθ` (θ and θ + 180° are the same plane).
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalPlane {
    step_deg: f64,
    /// Per plane: (cos²θ, sin²θ, 2 sinθ cosθ).
    weights: Vec<[f64; 3]>,
}

impl CriticalPlane {
    /// Planes every `step_deg` degrees; `step_deg` must divide 180° into a whole number of
    /// steps (1 to 180 planes) (key `critical_plane.step_deg`).
    pub fn new(step_deg: f64) -> Result<Self, ParamError> {
        let key = "critical_plane.step_deg";
        if !(step_deg.is_finite() && step_deg > 0.0 && step_deg <= 180.0) {
            return Err(ParamError::new(
                key,
                format!("an angle in (0, 180] degrees, got {step_deg}"),
            ));
        }
        let n = (180.0 / step_deg).round();
        if ((n * step_deg) - 180.0).abs() > 1e-9 * 180.0 || n > 180.0 {
            return Err(ParamError::new(
                key,
                format!(
                    "a step dividing 180 degrees into 1 to 180 equal parts (10 gives 18 planes), got {step_deg}"
                ),
            ));
        }
        let weights = (0..n as usize)
            .map(|k| {
                let t = (k as f64 * step_deg).to_radians();
                let (s, c) = t.sin_cos();
                [c * c, s * s, 2.0 * s * c]
            })
            .collect();
        Ok(Self { step_deg, weights })
    }

    /// The step between planes \[deg\].
    pub fn step_deg(&self) -> f64 {
        self.step_deg
    }

    /// Number of planes.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Always false (there is at least one plane).
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// Angle of plane `k` (its normal against the x axis) \[deg\].
    pub fn angle_deg(&self, k: usize) -> f64 {
        k as f64 * self.step_deg
    }

    /// Normal stress on plane `k` for each sample: `out[i] = σn(θ_k)` of `input[i]` \[Pa\].
    pub fn normal_stress(
        &self,
        k: usize,
        input: &[PlaneStress],
        out: &mut [f64],
    ) -> Result<(), MultiaxialError> {
        check_len("out", input.len(), out.len())?;
        let [a, b, c] = *self.weights.get(k).ok_or_else(|| {
            ParamError::new(
                "critical_plane.plane",
                format!("a plane index below {}, got {k}", self.len()),
            )
        })?;
        for (o, s) in out.iter_mut().zip(input) {
            *o = a * s.sxx + b * s.syy + c * s.sxy;
        }
        Ok(())
    }

    /// Streams a chunk plane by plane: for each plane `k` the normal stress history of the
    /// chunk is written into `scratch` (at least as long as `input`) and `f(k, history)` is
    /// called. Use it to feed one rainflow counter per plane with any sink.
    pub fn for_each_plane<E>(
        &self,
        input: &[PlaneStress],
        scratch: &mut [f64],
        mut f: impl FnMut(usize, &[f64]) -> Result<(), E>,
    ) -> Result<(), E>
    where
        E: From<MultiaxialError>,
    {
        if scratch.len() < input.len() {
            return Err(MultiaxialError::Length {
                argument: "scratch",
                expected: input.len(),
                found: scratch.len(),
            }
            .into());
        }
        let buf = &mut scratch[..input.len()];
        for k in 0..self.len() {
            self.normal_stress(k, input, buf)?;
            f(k, buf)?;
        }
        Ok(())
    }
}

/// Samples buffered per plane by [`CriticalPlaneDamage::push`].
const PLANE_BLOCK: usize = 2048;

/// Critical-plane damage: one rainflow counter and Miner accumulator per plane; the plane
/// with the largest damage wins.
///
/// ```
/// use fatigue::multiaxial::{CriticalPlaneDamage, PlaneStress};
/// use fatigue::{BelowKnee, MeanStressCorrection, RainflowOptions, SnCurve, StressMeasure};
/// let sn = SnCurve::new(StressMeasure::Range, 100e6, 2e6, 3.0, BelowKnee::Elementary)?;
/// // Planes every 15°, so that 45° and 135° are among them.
/// let mut cp = CriticalPlaneDamage::new(15.0, RainflowOptions::default(), sn, MeanStressCorrection::None)?;
/// // Alternating pure shear of 50 MPa: the worst planes are at 45° and 135°, range 100 MPa.
/// let h: Vec<PlaneStress> = (0..201).map(|i| PlaneStress::new(0.0, 0.0, if i % 2 == 0 { 50e6 } else { -50e6 })).collect();
/// cp.push(&h)?;
/// let r = cp.finish();
/// assert!(r.worst_angle_deg == 45.0 || r.worst_angle_deg == 135.0);
/// assert!((r.worst.damage / (100.0 / 2e6) - 1.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct CriticalPlaneDamage {
    planes: CriticalPlane,
    counters: Vec<(Rainflow, DamageAccumulator)>,
    buf: Vec<f64>,
}

/// Result of a critical-plane damage assessment.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalPlaneReport {
    /// Angle of each plane \[deg\].
    pub angles_deg: Vec<f64>,
    /// Damage report of each plane.
    pub planes: Vec<DamageReport>,
    /// Index of the plane with the largest damage (the first of equals).
    pub worst_plane: usize,
    /// Angle of that plane \[deg\].
    pub worst_angle_deg: f64,
    /// Its damage report.
    pub worst: DamageReport,
}

impl CriticalPlaneDamage {
    /// A new assessment with planes every `step_deg` degrees, the counting `options`, the S-N
    /// `curve` and the mean-stress `correction` (the same for every plane).
    pub fn new(
        step_deg: f64,
        options: RainflowOptions,
        curve: SnCurve,
        correction: MeanStressCorrection,
    ) -> Result<Self, MultiaxialError> {
        let planes = CriticalPlane::new(step_deg)?;
        let mut counters = Vec::with_capacity(planes.len());
        for _ in 0..planes.len() {
            counters.push((
                Rainflow::with_options(options)?,
                DamageAccumulator::new(curve, correction)?,
            ));
        }
        Ok(Self {
            planes,
            counters,
            buf: vec![0.0; PLANE_BLOCK],
        })
    }

    /// The planes.
    pub fn planes(&self) -> &CriticalPlane {
        &self.planes
    }

    /// Counts a chunk of plane stress states (any length; processed in blocks of a fixed
    /// buffer, no allocation).
    pub fn push(&mut self, chunk: &[PlaneStress]) -> Result<(), MultiaxialError> {
        for block in chunk.chunks(PLANE_BLOCK) {
            let buf = &mut self.buf[..block.len()];
            for (k, (rf, dmg)) in self.counters.iter_mut().enumerate() {
                self.planes.normal_stress(k, block, buf)?;
                rf.push(buf, dmg)?;
            }
        }
        Ok(())
    }

    /// Ends the histories (residue per the counting options) and reports every plane and the
    /// worst one.
    pub fn finish(self) -> CriticalPlaneReport {
        let angles_deg: Vec<f64> = (0..self.planes.len())
            .map(|k| self.planes.angle_deg(k))
            .collect();
        let planes: Vec<DamageReport> = self
            .counters
            .into_iter()
            .map(|(rf, mut dmg)| {
                rf.finish(&mut dmg);
                dmg.report()
            })
            .collect();
        let mut worst_plane = 0;
        for (k, p) in planes.iter().enumerate() {
            if p.damage > planes[worst_plane].damage {
                worst_plane = k;
            }
        }
        CriticalPlaneReport {
            worst_angle_deg: angles_deg[worst_plane],
            worst: planes[worst_plane],
            angles_deg,
            planes,
            worst_plane,
        }
    }
}

#[cfg(test)]
mod tests {

    /// The fast radius (direct square root inside the safe range, `hypot` outside) is within
    /// 2 ulp of `hypot` everywhere, and the in-place beam loop equals the scalar
    /// `PlaneStress::beam(..).abs_max_principal()` bit for bit, also when one value forces
    /// the fallback (1e200: its square would overflow; 1e-200: underflow).
    #[test]
    fn fast_radius_and_beam_loop_agree_with_hypot_and_the_scalar_path() {
        let values = [
            0.0, -0.0, 1.0, -3.5e7, 2.25e8, 1e-3, 7.0e149, 1e-149, 1e200, -1e-200, 123.456,
        ];
        for &a in &values {
            for &b in &values {
                let fast = radius_of(a, b);
                let slow = a.hypot(b);
                assert!(
                    (fast - slow).abs() <= 2.0 * f64::EPSILON * slow,
                    "{a} {b}: {fast} vs {slow}"
                );
            }
        }
        let base: Vec<f64> = (0..37).map(|i| (i as f64 - 18.0) * 1.7e6).collect();
        let tau: Vec<f64> = (0..37).map(|i| ((i * 7) % 11) as f64 * -0.9e6).collect();
        for poison in [None, Some(1e200), Some(1e-200)] {
            let mut sigma = base.clone();
            if let Some(p) = poison {
                sigma[20] = p;
            }
            let expect: Vec<f64> = sigma
                .iter()
                .zip(&tau)
                .map(|(&s, &t)| PlaneStress::beam(s, t).abs_max_principal())
                .collect();
            beam_abs_max_principal_in_place(&mut sigma, &tau);
            for (k, (x, y)) in sigma.iter().zip(&expect).enumerate() {
                assert_eq!(
                    x.to_bits(),
                    y.to_bits(),
                    "{poison:?} sample {k}: {x} vs {y}"
                );
            }
        }
    }
    use super::*;

    // Closed forms are evaluated with a handful of flops each: 1e-14 of the stress scale
    // (a few ulps; every stress below is O(1e8) Pa).
    const TOL: f64 = 1e-14;

    fn close(a: f64, b: f64, scale: f64) -> bool {
        (a - b).abs() <= TOL * scale
    }

    #[test]
    fn val_pure_shear_closed_forms() {
        let tau = 73e6;
        let p = PlaneStress::new(0.0, 0.0, tau);
        assert_eq!(p.principal(), (tau, -tau));
        // Tie: the positive principal.
        assert_eq!(p.abs_max_principal(), tau);
        assert!(close(p.von_mises(), 3f64.sqrt() * tau, tau));
        assert!(close(p.signed_von_mises(), 3f64.sqrt() * tau, tau));
        let n = PlaneStress::new(0.0, 0.0, -tau);
        assert_eq!(n.abs_max_principal(), tau);
        // The 3-D path agrees.
        let t = StressTensor::from(p);
        let e = t.principal();
        assert!(close(e[0], tau, tau) && e[1].abs() <= TOL * tau && close(e[2], -tau, tau));
        assert!(close(t.von_mises(), 3f64.sqrt() * tau, tau));
        // Shear in the yz plane only.
        let t = StressTensor {
            yz: tau,
            ..Default::default()
        };
        assert!(close(t.abs_max_principal(), tau, tau));
        assert!(close(t.von_mises(), 3f64.sqrt() * tau, tau));
    }

    #[test]
    fn val_uniaxial_closed_forms() {
        for s in [120e6, -85e6] {
            let p = PlaneStress::new(s, 0.0, 0.0);
            assert_eq!(p.abs_max_principal(), s);
            assert!(close(p.von_mises(), s.abs(), s.abs()));
            assert!(close(p.signed_von_mises(), s, s.abs()));
            assert_eq!(p.normal(), s);
            let q = PlaneStress::new(0.0, s, 0.0);
            assert_eq!(q.abs_max_principal(), s);
            assert_eq!(q.normal(), 0.0);
            let t = StressTensor {
                zz: s,
                ..Default::default()
            };
            assert_eq!(t.abs_max_principal(), s);
            assert!(close(t.von_mises(), s.abs(), s.abs()));
        }
        let z = PlaneStress::default();
        assert_eq!(z.abs_max_principal(), 0.0);
        assert_eq!(z.signed_von_mises(), 0.0);
    }

    #[test]
    fn val_rotated_uniaxial_and_biaxial_states() {
        // A uniaxial stress s along the direction at angle a, written in x-y axes:
        // sxx = s cos²a, syy = s sin²a, sxy = s sin a cos a. Its principals are (s, 0) for any a.
        for a_deg in [0.0f64, 17.0, 45.0, 90.0, 133.0] {
            let a = a_deg.to_radians();
            for s in [200e6, -150e6] {
                let p = PlaneStress::new(
                    s * a.cos().powi(2),
                    s * a.sin().powi(2),
                    s * a.sin() * a.cos(),
                );
                assert!(close(p.abs_max_principal(), s, s.abs()), "{a_deg} {s}");
                assert!(close(p.signed_von_mises(), s, s.abs()));
                // The normal stress on the plane at a is s; at a + 90° it is 0.
                assert!(close(p.normal_at(a), s, s.abs()));
                assert!(p.normal_at(a + std::f64::consts::FRAC_PI_2).abs() <= 4.0 * TOL * s.abs());
            }
        }
        // A biaxial state (s1, s2) rotated by any angle keeps its invariants.
        let base = PlaneStress::new(180e6, -60e6, 0.0);
        let vm = (180e6f64.powi(2) + 180e6 * 60e6 + 60e6f64.powi(2)).sqrt();
        for a_deg in [0.0f64, 10.0, 33.0, 90.0, 160.0] {
            let r = base.rotated(a_deg.to_radians());
            assert!(close(r.abs_max_principal(), 180e6, 2e8));
            assert!(close(r.von_mises(), vm, 2e8));
            let (s1, s2) = r.principal();
            assert!(close(s1, 180e6, 2e8) && close(s2, -60e6, 2e8));
            // The rotation back gives the original state.
            let b = r.rotated(-a_deg.to_radians());
            assert!(close(b.sxx, base.sxx, 2e8) && close(b.syy, base.syy, 2e8));
            assert!(b.sxy.abs() <= 2e8 * TOL);
        }
        // Compression-dominated: the abs-max principal is negative.
        let c = PlaneStress::new(-200e6, 50e6, 30e6);
        let (s1, s2) = c.principal();
        assert!(s2 < 0.0 && s2.abs() > s1.abs());
        assert_eq!(c.abs_max_principal(), s2);
        assert!(c.signed_von_mises() < 0.0);
    }

    #[test]
    fn val_tensor_rotation_invariance_and_repeated_roots() {
        // diag(3, -1, -1) e8 rotated by a proper rotation R: principals (3, -1, -1) e8 exactly
        // (a repeated pair, where the cubic formula would lose digits).
        let d = [3e8, -1e8, -1e8];
        let (a, b) = (0.3f64, 1.1f64);
        // R = Rz(a) Rx(b)
        let rz = [
            [a.cos(), -a.sin(), 0.0],
            [a.sin(), a.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, b.cos(), -b.sin()],
            [0.0, b.sin(), b.cos()],
        ];
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    r[i][j] += rz[i][k] * rx[k][j];
                }
            }
        }
        let mut s = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    s[i][j] += r[i][k] * d[k] * r[j][k];
                }
            }
        }
        let t = StressTensor {
            xx: s[0][0],
            yy: s[1][1],
            zz: s[2][2],
            xy: s[0][1],
            yz: s[1][2],
            zx: s[2][0],
        };
        let e = t.principal();
        // Rounding in building the rotated tensor: a few ulps of 3e8.
        for (got, want) in e.iter().zip([3e8, -1e8, -1e8]) {
            assert!((got - want).abs() < 1e-14 * 3e8 * 8.0, "{e:?}");
        }
        assert!((t.abs_max_principal() - 3e8).abs() < 1e-13 * 3e8);
        assert!((t.von_mises() - 4e8).abs() < 1e-13 * 4e8);
    }

    #[test]
    fn combine_checks_lengths_and_matches_per_sample() {
        let xs = [1e6, -2e6, 3e6];
        let ys = [0.5e6, 0.0, -1e6];
        let ts = [0.2e6, 1e6, 0.0];
        let mut out = [0.0; 3];
        combine_components(Combination::SignedVonMises, &xs, &ys, &ts, &mut out).unwrap();
        for i in 0..3 {
            assert_eq!(
                out[i],
                PlaneStress::new(xs[i], ys[i], ts[i]).signed_von_mises()
            );
        }
        let e = combine_components(Combination::Normal, &xs, &ys[..2], &ts, &mut out).unwrap_err();
        assert_eq!(
            e,
            MultiaxialError::Length {
                argument: "syy",
                expected: 3,
                found: 2
            }
        );
        let mut short = [0.0; 2];
        assert!(combine_beam(Combination::Normal, &xs, &ts, &mut short).is_err());
        combine_beam(Combination::AbsMaxPrincipal, &xs, &ts, &mut out).unwrap();
        assert_eq!(out[1], PlaneStress::beam(-2e6, 1e6).abs_max_principal());
        let states: Vec<PlaneStress> = (0..3)
            .map(|i| PlaneStress::new(xs[i], ys[i], ts[i]))
            .collect();
        let mut o2 = [0.0; 3];
        combine(Combination::SignedVonMises, &states, &mut o2).unwrap();
        assert_eq!(out.len(), o2.len());
        combine(Combination::Normal, &states, &mut o2).unwrap();
        assert_eq!(o2, xs);
    }

    #[test]
    fn critical_plane_parameters_and_planes() {
        let cp = CriticalPlane::new(10.0).unwrap();
        assert_eq!(cp.len(), 18);
        assert_eq!(cp.angle_deg(17), 170.0);
        assert_eq!(CriticalPlane::new(180.0).unwrap().len(), 1);
        for bad in [0.0, -5.0, 7.0, 200.0, f64::NAN] {
            assert_eq!(
                CriticalPlane::new(bad).unwrap_err().key,
                "critical_plane.step_deg"
            );
        }
        // The plane normal stress equals the rotated state's sxx.
        let p = PlaneStress::new(80e6, -30e6, 45e6);
        let mut out = [0.0];
        for k in 0..cp.len() {
            cp.normal_stress(k, &[p], &mut out).unwrap();
            let want = p.rotated(cp.angle_deg(k).to_radians()).sxx;
            assert!(close(out[0], want, 1e8), "{k}");
        }
        assert!(cp.normal_stress(18, &[p], &mut out).is_err());
        // The largest plane normal stress never exceeds the largest principal stress and comes
        // within the angular step of it.
        let (s1, _) = p.principal();
        let mut best = f64::NEG_INFINITY;
        for k in 0..cp.len() {
            cp.normal_stress(k, &[p], &mut out).unwrap();
            best = best.max(out[0]);
        }
        assert!(best <= s1 * (1.0 + TOL));
        // σn(θ) = c + r cos(2(θ − θp)): a 5° miss costs at most r (1 − cos 10°).
        assert!(s1 - best <= p.radius() * (1.0 - 10f64.to_radians().cos()) + TOL * 1e8);
    }

    fn elementary_curve() -> SnCurve {
        use crate::sn::{BelowKnee, StressMeasure};
        SnCurve::new(StressMeasure::Range, 100e6, 2e6, 3.0, BelowKnee::Elementary).unwrap()
    }

    #[test]
    fn val_critical_plane_uniaxial_damage_scales_with_cos6() {
        // sxx(t) only: σn(θ) = cos²θ sxx(t), so with a single-slope curve (m = 3, no knee) the
        // damage on plane θ is D(0) cos⁶θ, and plane 0 is exactly the direct count of sxx.
        let hist: Vec<PlaneStress> = (0..3000)
            .map(|i| {
                let t = i as f64 * 0.37;
                PlaneStress::new(90e6 * t.sin() + 40e6 * (2.3 * t).cos(), 0.0, 0.0)
            })
            .collect();
        let mut cp = CriticalPlaneDamage::new(
            10.0,
            RainflowOptions::default(),
            elementary_curve(),
            MeanStressCorrection::None,
        )
        .unwrap();
        cp.push(&hist).unwrap();
        let r = cp.finish();
        let sxx: Vec<f64> = hist.iter().map(|p| p.sxx).collect();
        let mut direct =
            DamageAccumulator::new(elementary_curve(), MeanStressCorrection::None).unwrap();
        let mut rf = Rainflow::with_options(RainflowOptions::default()).unwrap();
        rf.push(&sxx, &mut direct).unwrap();
        rf.finish(&mut direct);
        assert_eq!(r.planes[0], direct.report());
        assert_eq!(r.worst_plane, 0);
        for (k, p) in r.planes.iter().enumerate() {
            let c = r.angles_deg[k].to_radians().cos();
            let want = direct.report().damage * c.powi(6);
            // Scaling every sample by cos²θ keeps the rainflow cycles and scales each range:
            // 1e-12 relative covers the rounding of the products; planes near 90° carry ~0.
            assert!(
                (p.damage - want).abs() <= 1e-12 * direct.report().damage,
                "{k}"
            );
        }
    }

    #[test]
    fn val_alternating_shear_abs_max_principal_rectifies_critical_plane_does_not() {
        // τxy = ±τ alternating: the abs-max principal is +τ at every sample (ties go positive),
        // so it sees no cycle at all; the 45° plane sees ±τ, range 2τ.
        let tau = 60e6;
        let hist: Vec<PlaneStress> = (0..101)
            .map(|i| PlaneStress::new(0.0, 0.0, if i % 2 == 0 { tau } else { -tau }))
            .collect();
        let mut out = vec![0.0; hist.len()];
        combine(Combination::AbsMaxPrincipal, &hist, &mut out).unwrap();
        assert!(out.iter().all(|v| *v == tau));
        let mut cp = CriticalPlaneDamage::new(
            45.0,
            RainflowOptions::default(),
            elementary_curve(),
            MeanStressCorrection::None,
        )
        .unwrap();
        cp.push(&hist).unwrap();
        let r = cp.finish();
        // 50 full cycles of range 120 MPa (ASTM half-cycle residue: 100 ranges, each ½).
        let want = 50.0 / (2e6 * (100.0f64 / 120.0).powi(3));
        assert!(
            (r.worst.damage / want - 1.0).abs() < 1e-12,
            "{:?}",
            r.planes
        );
        assert!(r.worst_angle_deg == 45.0 || r.worst_angle_deg == 135.0);
        // Planes 0° and 90° carry no normal stress (at 90° only the rounding of cos 90°,
        // 7e-9 Pa).
        assert_eq!(r.planes[0].damage, 0.0);
        assert!(r.planes[2].damage < 1e-40 * r.worst.damage);
    }

    #[test]
    fn critical_plane_chunked_equals_one_shot() {
        let hist: Vec<PlaneStress> = (0..5000)
            .map(|i| {
                let t = i as f64 * 0.11;
                PlaneStress::new(
                    50e6 * t.sin(),
                    30e6 * (0.7 * t).cos(),
                    20e6 * (1.9 * t).sin(),
                )
            })
            .collect();
        let make = || {
            CriticalPlaneDamage::new(
                10.0,
                RainflowOptions::default(),
                elementary_curve(),
                MeanStressCorrection::None,
            )
            .unwrap()
        };
        let mut whole = make();
        whole.push(&hist).unwrap();
        let mut chunked = make();
        for c in hist.chunks(333) {
            chunked.push(c).unwrap();
        }
        assert_eq!(whole.finish(), chunked.finish());
        let mut bad = make();
        let e = bad
            .push(&[PlaneStress::new(f64::NAN, 0.0, 0.0)])
            .unwrap_err();
        assert!(matches!(e, MultiaxialError::Rainflow(_)));
    }

    #[test]
    fn for_each_plane_streams_with_caller_scratch() {
        let cp = CriticalPlane::new(45.0).unwrap();
        let input = [
            PlaneStress::new(1.0, 2.0, 3.0),
            PlaneStress::new(-1.0, 0.0, 0.5),
        ];
        let mut scratch = [0.0; 8];
        let mut seen = Vec::new();
        cp.for_each_plane::<MultiaxialError>(&input, &mut scratch, |k, h| {
            seen.push((k, h.to_vec()));
            Ok(())
        })
        .unwrap();
        assert_eq!(seen.len(), 4);
        assert_eq!(seen[0].1, vec![1.0, -1.0]); // θ = 0: sxx
        // θ = 90°: syy, up to the rounding of cos 90° = 6.1e-17 (2 sin cos · 3 = 3.7e-16).
        assert!((seen[2].1[0] - 2.0).abs() < 1e-15);
        let mut tiny = [0.0; 1];
        assert!(
            cp.for_each_plane::<MultiaxialError>(&input, &mut tiny, |_, _| Ok(()))
                .is_err()
        );
    }
}
