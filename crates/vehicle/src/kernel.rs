//! Hot-loop kernels of the simulators: static-size column-major matrix-vector products for
//! the exact step ([`Stepper`], shared by the linear and the switched simulator) and for the
//! output maps ([`OutputMaps`]). Fixed sizes, no allocation.
//!
//! Every sum is written out in a fixed order (two interleaved partial sums over the columns,
//! each accumulated in column order) with fused multiply-adds, which IEEE 754 rounds
//! correctly (once) wherever they run: in hardware in the AVX2+FMA / AVX-512 builds of the
//! loop, through libm's `fma` in the portable build. The result therefore does not depend on
//! the instruction set: all builds give bit-identical results.

use nalgebra::{Dim, Matrix, RawStorage, SMatrix};

use crate::dims::{N_DOF, N_ELEMENT, N_STATE, N_WHEEL, VecDof};
use crate::discrete::Hold;
use crate::model::{ContactMask, TruckModel};
use crate::record::{HorizontalLoad, Record};

/// An `r x C` matrix (`r <= R`) stored by columns, each padded with zeros to `R` rows.
#[derive(Debug, Clone)]
pub(crate) struct ColMatrix<const R: usize, const C: usize> {
    cols: [[f64; R]; C],
}

impl<const R: usize, const C: usize> ColMatrix<R, C> {
    /// From `f(i, j)` for rows `i < rows` (at most `R`); the padding rows stay zero.
    pub(crate) fn from_fn(rows: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let mut cols = [[0.0; R]; C];
        for (j, col) in cols.iter_mut().enumerate() {
            for (i, v) in col.iter_mut().enumerate().take(rows) {
                *v = f(i, j);
            }
        }
        ColMatrix { cols }
    }

    /// Sets entry `(i, j)` (ignored outside the matrix).
    pub(crate) fn set(&mut self, i: usize, j: usize, v: f64) {
        if let Some(slot) = self.cols.get_mut(j).and_then(|c| c.get_mut(i)) {
            *slot = v;
        }
    }

    /// From a matrix with at most `R` rows and `C` columns (the rest stays zero).
    pub(crate) fn from_matrix<RS: Dim, CS: Dim, S: RawStorage<f64, RS, CS>>(
        m: &Matrix<f64, RS, CS, S>,
    ) -> Self {
        Self::from_fn(m.nrows(), |i, j| m.get((i, j)).copied().unwrap_or(0.0))
    }

    /// `M v` with four interleaved partial sums (columns `j mod 4`), for products that
    /// sit on a dependency chain (the Taylor recurrence); not bit-compatible with
    /// [`ColMatrix::apply`].
    #[inline(always)]
    pub(crate) fn apply4(&self, v: &[f64; C]) -> [f64; R] {
        let mut a0 = [0.0; R];
        let mut a1 = [0.0; R];
        let mut a2 = [0.0; R];
        let mut a3 = [0.0; R];
        let mut cols = self.cols.chunks_exact(4);
        let mut vals = v.chunks_exact(4);
        for (c, x) in cols.by_ref().zip(vals.by_ref()) {
            if let ([c0, c1, c2, c3], [x0, x1, x2, x3]) = (c, x) {
                for (((((e0, e1), e2), e3), (m0, m1)), (m2, m3)) in a0
                    .iter_mut()
                    .zip(a1.iter_mut())
                    .zip(a2.iter_mut())
                    .zip(a3.iter_mut())
                    .zip(c0.iter().zip(c1))
                    .zip(c2.iter().zip(c3))
                {
                    *e0 = m0.mul_add(*x0, *e0);
                    *e1 = m1.mul_add(*x1, *e1);
                    *e2 = m2.mul_add(*x2, *e2);
                    *e3 = m3.mul_add(*x3, *e3);
                }
            }
        }
        for ((c, x), acc) in cols
            .remainder()
            .iter()
            .zip(vals.remainder())
            .zip([&mut a0, &mut a1, &mut a2])
        {
            for (e, m) in acc.iter_mut().zip(c) {
                *e = m.mul_add(*x, *e);
            }
        }
        for (((e0, e1), e2), e3) in a0.iter_mut().zip(&a1).zip(&a2).zip(&a3) {
            *e0 = (*e0 + e1) + (e2 + e3);
        }
        a0
    }

    /// `M v` as `(sum over even columns) + (sum over odd columns)`, each partial sum
    /// accumulated in column order with fused multiply-adds (`f64::mul_add`, one rounding).
    #[inline(always)]
    pub(crate) fn apply(&self, v: &[f64; C]) -> [f64; R] {
        let mut even = [0.0; R];
        let mut odd = [0.0; R];
        let mut cols = self.cols.chunks_exact(2);
        let mut vals = v.chunks_exact(2);
        for (c, x) in cols.by_ref().zip(vals.by_ref()) {
            if let ([c0, c1], [x0, x1]) = (c, x) {
                for ((e, o), (a, b)) in even.iter_mut().zip(odd.iter_mut()).zip(c0.iter().zip(c1)) {
                    *e = a.mul_add(*x0, *e);
                    *o = b.mul_add(*x1, *o);
                }
            }
        }
        if let (Some(c), Some(x)) = (cols.remainder().first(), vals.remainder().first()) {
            for (e, a) in even.iter_mut().zip(c) {
                *e = a.mul_add(*x, *e);
            }
        }
        for (e, o) in even.iter_mut().zip(&odd) {
            *e += o;
        }
        even
    }
}

/// Rows of the step matrix, 22 padded to a multiple of 8 lanes.
pub(crate) const STEP_ROWS: usize = 24;
/// Columns of the FOH step `[Gq0 | Gq1 | Phi]`.
pub(crate) const FOH_COLS: usize = N_STATE + 2 * N_WHEEL;
/// Columns of the Hermite step `[Gq0 | Gdq0 | Gq1 | Gdq1 | Phi]`.
pub(crate) const HERMITE_COLS: usize = N_STATE + 4 * N_WHEEL;

/// Padded row counts of the output maps.
const R16: usize = 16;
const R8: usize = 8;
/// Columns of the force map acting on `[Z; Z'; q; q']`.
pub(crate) const ZQ: usize = N_STATE + 2 * N_WHEEL;

/// Copies `src` into `dst` from position `at`.
#[inline(always)]
pub(crate) fn put(dst: &mut [f64], at: usize, src: &[f64]) {
    if let Some(d) = dst.get_mut(at..at + src.len()) {
        d.copy_from_slice(src);
    }
}

/// The exact step `y_{k+1} = Phi y_k + G0 v_k + G1 v_{k+1}` of the physical state
/// `y = [Z; Z']` (`S` states, `W` inputs) as one matrix acting on the stacked vector
/// `[v_k; v_{k+1}; y_k]`, with `v = q` (FOH, `CF = S + 2W` columns) or `v = [q; q']`
/// (Hermite, `CH = S + 4W`); `R >= S` padded rows.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // both inline on purpose: no indirection in the hot loop
pub(crate) enum Stepper<const R: usize, const CF: usize, const CH: usize> {
    Foh(ColMatrix<R, CF>),
    Hermite(ColMatrix<R, CH>),
}

impl<const R: usize, const CF: usize, const CH: usize> Stepper<R, CF, CH> {
    /// The step of the physical state from the exact discretization of Eq. 28's
    /// `x2 = y - E q`, `E = [0; M^-1 Ct]`: `y_{k+1} = Phi y_k + (Gq0 - Phi E) q_k +
    /// (Gq1 + E) q_{k+1} + Gd0 q'_k + Gd1 q'_{k+1}`, the same exact solution, with `Z'` read
    /// off the state without an extra product per step.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn physical<const N: usize, const S: usize, const W: usize>(
        hold: Hold,
        phi: &SMatrix<f64, S, S>,
        gamma_q0: &SMatrix<f64, S, W>,
        gamma_q1: &SMatrix<f64, S, W>,
        gamma_dq0: &SMatrix<f64, S, W>,
        gamma_dq1: &SMatrix<f64, S, W>,
        m_inv_ct: &SMatrix<f64, N, W>,
    ) -> Self {
        let mut e = SMatrix::<f64, S, W>::zeros();
        e.fixed_view_mut::<N, W>(N, 0).copy_from(m_inv_ct);
        let gq0 = gamma_q0 - phi * e;
        let gq1 = gamma_q1 + e;
        match hold {
            Hold::Foh => Stepper::Foh(step_matrix(phi, &[&gq0, &gq1])),
            Hold::Hermite => {
                Stepper::Hermite(step_matrix(phi, &[&gq0, gamma_dq0, &gq1, gamma_dq1]))
            }
        }
    }

    /// One step from `cur = [y_k; q_k; q'_k]` to the inputs `(q, dq)` of the next sample:
    /// `y_{k+1}` in the first `S` entries. The stacked vector puts the inputs first and the
    /// state last, so that most of the product can run before the previous step has
    /// finished.
    #[inline(always)]
    pub(crate) fn step<const S: usize, const W: usize>(
        &self,
        cur: &[f64],
        q: &[f64; W],
        dq: &[f64; W],
    ) -> [f64; R] {
        let (y, prev) = cur.split_at(S.min(cur.len()));
        match self {
            Stepper::Foh(m) => {
                let mut v = [0.0; CF];
                put(&mut v, 0, prev.get(..W).unwrap_or(&[]));
                put(&mut v, W, q);
                put(&mut v, 2 * W, y);
                m.apply(&v)
            }
            Stepper::Hermite(m) => {
                let mut v = [0.0; CH];
                put(&mut v, 0, prev.get(..2 * W).unwrap_or(&[]));
                put(&mut v, 2 * W, q);
                put(&mut v, 3 * W, dq);
                put(&mut v, 4 * W, y);
                m.apply(&v)
            }
        }
    }
}

/// `[blocks... | Phi]` as a padded column-major step matrix.
fn step_matrix<const S: usize, const W: usize, const R: usize, const C: usize>(
    phi: &SMatrix<f64, S, S>,
    blocks: &[&SMatrix<f64, S, W>],
) -> ColMatrix<R, C> {
    let n_in = blocks.len() * W;
    ColMatrix::from_fn(S, |i, j| {
        if j >= n_in {
            phi.get((i, j - n_in)).copied().unwrap_or(0.0)
        } else {
            blocks
                .get(j / W)
                .and_then(|m| m.get((i, j % W)))
                .copied()
                .unwrap_or(0.0)
        }
    })
}

/// `v[at..at + L]` as an array reference.
#[inline(always)]
pub(crate) fn sub<const L: usize>(v: &[f64], at: usize) -> Option<&[f64; L]> {
    v.get(at..at + L)
        .and_then(|b| <&[f64; L]>::try_from(b).ok())
}

/// Static output maps, in the element form of `y = C x + D q + E q'`:
/// element forces `F_e = k_e (g_e . Z + q_w) + c_e (g_e . Z' + q'_w)` as one matrix acting on
/// `[Z; Z'; q; q']`; `Z'' = W F` with `W = -M^-1 G^T` (G the element gradients, rows);
/// point accelerations `P Z'' = (P W) F`.
#[derive(Debug, Clone)]
pub(crate) struct OutputMaps {
    /// Force per `[Z; Z']`: rows `k_e g_e` and `c_e g_e`.
    force: ColMatrix<R16, N_STATE>,
    /// Road input wheel of each element (tires), with its `k_e`, `c_e`.
    road: [Option<(usize, f64, f64)>; N_ELEMENT],
    w: ColMatrix<R16, N_ELEMENT>,
    pw: ColMatrix<R8, N_ELEMENT>,
}

impl OutputMaps {
    pub(crate) fn new(model: &TruckModel) -> Self {
        type Gz = nalgebra::SMatrix<f64, N_ELEMENT, N_DOF>;
        let mut gz = Gz::zeros();
        let mut force = ColMatrix::<R16, N_STATE>::from_fn(0, |_, _| 0.0);
        let mut road = [None; N_ELEMENT];
        for (e, el) in model.elements().iter().enumerate().take(N_ELEMENT) {
            if !el.active {
                continue;
            }
            gz.row_mut(e).copy_from(&el.gradient.transpose());
            for (j, g) in el.gradient.iter().enumerate() {
                force.set(e, j, el.stiffness * g);
                force.set(e, N_DOF + j, el.damping * g);
            }
            if let (Some(w), Some(slot)) = (el.road_input.filter(|&w| w < N_WHEEL), road.get_mut(e))
            {
                *slot = Some((w, el.stiffness, el.damping));
            }
        }
        let m_inv = nalgebra::SMatrix::<f64, N_DOF, N_DOF>::from_diagonal(model.m_inv_diagonal());
        let w = -(m_inv * gz.transpose());
        let p = model.points();
        let rows: [&VecDof; 6] = [
            &p.frame[0],
            &p.frame[1],
            &p.frame[2],
            &p.frame[3],
            &p.tire[0],
            &p.tire[1],
        ];
        let mut pts = nalgebra::SMatrix::<f64, 6, N_DOF>::zeros();
        for (r, g) in rows.iter().enumerate() {
            pts.row_mut(r).copy_from(&g.transpose());
        }
        OutputMaps {
            force,
            road,
            w: ColMatrix::from_matrix(&w),
            pw: ColMatrix::from_matrix(&(pts * w)),
        }
    }

    /// All outputs at time `t` from `state = [Z; Z'; q; q']` and the grounding slopes
    /// `tan(theta)` of wheels 3, 4, 5, 6, with the tires of the bit set `airborne` (bit
    /// `i` = wheel `i + 1`) off the ground: their dynamic load is `-static` (total 0), and
    /// the accelerations include it. With `airborne = 0` (the linear model) no value changes.
    #[inline(always)]
    pub(crate) fn record(
        &self,
        t: f64,
        state: &[f64; ZQ],
        slope: &[f64; 4],
        static_tire: &[f64; N_WHEEL],
        horizontal: HorizontalLoad,
        airborne: u8,
    ) -> Record {
        let (y, input) = state.split_at(N_STATE);
        let (q, dq) = input.split_at(N_WHEEL);
        let mut yv = [0.0; N_STATE];
        put(&mut yv, 0, y);
        let f16 = self.force.apply(&yv);
        let mut f = [0.0; N_ELEMENT];
        for ((fe, fz), road) in f.iter_mut().zip(&f16).zip(&self.road) {
            *fe = match road {
                Some((w, _, _))
                    if (airborne as u32)
                        .checked_shr(*w as u32)
                        .is_some_and(|b| b & 1 == 1) =>
                {
                    -static_tire.get(*w).copied().unwrap_or(0.0)
                }
                Some((w, k, c)) => {
                    let qw = q.get(*w).copied().unwrap_or(0.0);
                    let dqw = dq.get(*w).copied().unwrap_or(0.0);
                    c.mul_add(dqw, k.mul_add(qw, *fz))
                }
                None => *fz,
            };
        }
        let zdd16 = self.w.apply(&f);
        let acc8 = self.pw.apply(&f);
        let mut z = [0.0; N_DOF];
        let mut zd = [0.0; N_DOF];
        let mut zdd = [0.0; N_DOF];
        let mut acc = [0.0; 6];
        put(&mut z, 0, state.get(..N_DOF).unwrap_or(&[]));
        put(&mut zd, 0, state.get(N_DOF..N_STATE).unwrap_or(&[]));
        put(&mut zdd, 0, zdd16.get(..N_DOF).unwrap_or(&[]));
        put(&mut acc, 0, acc8.get(..6).unwrap_or(&[]));
        let [f_a, f_b, f_e, f_f, f_g, f_h, fd1, fd2, fd3, fd4, fd5, fd6] = f;
        let vertical = match horizontal {
            HorizontalLoad::Total => [
                static_tire[2] + fd3,
                static_tire[3] + fd4,
                static_tire[4] + fd5,
                static_tire[5] + fd6,
            ],
            HorizontalLoad::Dynamic => [fd3, fd4, fd5, fd6],
        };
        let fh = [
            vertical[0] * slope[0] + vertical[2] * slope[2],
            vertical[1] * slope[1] + vertical[3] * slope[3],
        ];
        Record {
            t,
            z,
            zd,
            zdd,
            fs: [f_a, f_b, f_e + f_f, f_g + f_h, f_e, f_f, f_g, f_h],
            fh,
            fd: [fd1, fd2, fd3, fd4, fd5, fd6],
            acc,
            contact: !airborne & ContactMask::ALL.bits(),
        }
    }
}
