//! The exact solution of one contact state's linear ODE inside a step, with the held (cubic
//! or linear) road input, as its Taylor series about the segment start (scaled time
//! `r = t/h`, coefficients `d_n = h^n y^(n)`, recurrence `d_{n+1} = hA d_n + n! U_n`),
//! summed to rounding; and the held input itself.

use nalgebra::SMatrix;

use crate::VehicleError;
use crate::kernel::{ColMatrix, sub};

use super::plant::ModeMatrices;

/// Most Taylor terms of one segment.
pub(super) const MAX_TERMS: usize = 64;
/// A Taylor coefficient below this share of the largest is negligible (`2^-56`).
const NEGLIGIBLE: f64 = 1.0 / 72_057_594_037_927_936.0;

/// The recurrence of one contact state: the lower (`Z''`) block of `hA` and the input
/// terms, and the bound on the terms.
#[derive(Debug, Clone)]
pub(super) struct Recurrence<const N: usize, const W: usize, const RB: usize> {
    /// `h` times the lower-left block of A: `-h M^-1 K`.
    alz: ColMatrix<RB, N>,
    /// `h` times the lower-right block of A: `-h M^-1 C`.
    alv: ColMatrix<RB, N>,
    /// `h M^-1 Kt`.
    bk: ColMatrix<RB, W>,
    /// `M^-1 Ct`.
    bc: ColMatrix<RB, W>,
    /// `h M^-1 f`.
    bf: [f64; RB],
    /// `||(hA)^n||_1 / n!`, zero from where it is negligible: bounds the Taylor terms.
    power_norms: [f64; MAX_TERMS],
}

impl<const N: usize, const W: usize, const RB: usize> Recurrence<N, W, RB> {
    /// The recurrence of the contact state `mm` for the step `dt` [s].
    pub(super) fn new<const S: usize>(
        mm: &ModeMatrices<N, W, S>,
        dt: f64,
    ) -> Result<Self, VehicleError> {
        let mut bf = [0.0; RB];
        if let Some(f) = &mm.m_inv_f {
            for (slot, v) in bf.iter_mut().zip(f.iter()) {
                *slot = dt * v;
            }
        }
        Ok(Recurrence {
            alz: ColMatrix::from_fn(N, |i, j| dt * mm.a.get((N + i, j)).copied().unwrap_or(0.0)),
            alv: ColMatrix::from_fn(N, |i, j| {
                dt * mm.a.get((N + i, N + j)).copied().unwrap_or(0.0)
            }),
            bk: ColMatrix::from_fn(N, |i, j| {
                dt * mm.m_inv_kt.get((i, j)).copied().unwrap_or(0.0)
            }),
            bc: ColMatrix::from_fn(N, |i, j| mm.m_inv_ct.get((i, j)).copied().unwrap_or(0.0)),
            bf,
            power_norms: power_norms(&mm.a, dt)?,
        })
    }

    /// Number of Taylor coefficients for a segment of `len` steps: up to the second of two
    /// successive bounds `||(hA)^n||/n! len^n` below `2^-56` of the largest.
    #[inline(always)]
    fn terms_for(&self, len: f64) -> Option<usize> {
        let mut largest = 0.0f64;
        let mut power = 1.0;
        let mut quiet = 0;
        for (n, norm) in self.power_norms.iter().enumerate() {
            let bound = norm * power;
            largest = largest.max(bound);
            if n > 4 && bound <= NEGLIGIBLE * largest {
                quiet += 1;
                if quiet >= 2 {
                    return Some(n + 1);
                }
            } else {
                quiet = 0;
            }
            power *= len;
        }
        None
    }

    /// Taylor coefficients of the exact solution of the mode from `y` with the input cubic
    /// `b` (per tire, in seconds from the segment start), in scaled time `r = t/h`.
    #[inline(always)]
    pub(super) fn expand<const S: usize>(
        &self,
        y: &[f64; S],
        b: &[[f64; 4]; W],
        h: f64,
        len: f64,
        t: &mut Taylor<S>,
    ) -> Result<(), VehicleError> {
        // Input coefficients in scaled time: p[j] = b_j h^j.
        let hp = [1.0, h, h * h, h * h * h];
        let mut p = [[0.0; W]; 5];
        for (i, bi) in b.iter().enumerate() {
            for ((pj, bij), hj) in p.iter_mut().zip(bi).zip(hp) {
                if let Some(slot) = pj.get_mut(i) {
                    *slot = bij * hj;
                }
            }
        }
        // Forcing of the lower block: U_n = h M^-1 Kt p_n + M^-1 Ct (n+1) p_{n+1} (+ h M^-1 f).
        let mut u = [[0.0; RB]; 4];
        for (n, un) in u.iter_mut().enumerate() {
            let (Some(pn), Some(pn1)) = (p.get(n), p.get(n + 1)) else {
                continue;
            };
            let mut dp = [0.0; W];
            for (d, v) in dp.iter_mut().zip(pn1) {
                *d = (n + 1) as f64 * v;
            }
            let from_q = self.bk.apply(pn);
            let from_dq = self.bc.apply(&dp);
            for ((slot, a), c) in un.iter_mut().zip(&from_q).zip(&from_dq) {
                *slot = a + c;
            }
            if n == 0 {
                for (slot, f) in un.iter_mut().zip(&self.bf) {
                    *slot += f;
                }
            }
        }
        let Some(terms) = self.terms_for(len) else {
            return Err(VehicleError::Numerical(
                "contact: the Taylor series of the intra-step solution does not converge within 64 terms",
            ));
        };
        let Some(first) = t.c.first_mut() else {
            return Err(VehicleError::Numerical("contact: empty Taylor table"));
        };
        *first = *y;
        // Unscaled coefficients d_n = n! c_n = h^n y^(n)(0):
        //   d_{n+1}[Z] = h d_n[Z'],  d_{n+1}[Z'] = h(-M^-1 K) d_n[Z] + h(-M^-1 C) d_n[Z'] + n! U_n.
        // d_n[Z] = h d_{n-1}[Z'] is known a term ahead, so only the Z' -> Z' product is on the
        // dependency chain.
        const FACT: [f64; 4] = [1.0, 1.0, 2.0, 6.0];
        let zero = [0.0; N];
        for n in 0..terms.saturating_sub(1) {
            let (done, rest) = t.c.split_at_mut(n + 1);
            let (Some(dn), Some(next)) = (done.last(), rest.first_mut()) else {
                break;
            };
            let dz = sub::<N>(dn, 0).unwrap_or(&zero);
            let dv = sub::<N>(dn, N).unwrap_or(&zero);
            let pz = self.alz.apply4(dz);
            let pv = self.alv.apply4(dv);
            let (nz, nv) = next.split_at_mut(N);
            for (slot, v) in nz.iter_mut().zip(dv) {
                *slot = h * v;
            }
            match (u.get(n), FACT.get(n)) {
                (Some(un), Some(fact)) => {
                    for (((slot, a), b), f) in nv.iter_mut().zip(&pz).zip(&pv).zip(un) {
                        *slot = f.mul_add(*fact, a + b);
                    }
                }
                _ => {
                    for ((slot, a), b) in nv.iter_mut().zip(&pz).zip(&pv) {
                        *slot = a + b;
                    }
                }
            }
        }
        t.n = terms.min(MAX_TERMS);
        Ok(())
    }
}

/// `||(hA)^n||_1 / n!` for `n < MAX_TERMS`, set to zero from the second of two successive
/// values below `2^-60` of the largest on (the tail of an entire series).
fn power_norms<const S: usize>(
    a: &SMatrix<f64, S, S>,
    dt: f64,
) -> Result<[f64; MAX_TERMS], VehicleError> {
    let norm1 = |m: &SMatrix<f64, S, S>| {
        m.column_iter()
            .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let ah = a * dt;
    let mut p = SMatrix::<f64, S, S>::identity();
    let mut out = [0.0; MAX_TERMS];
    let mut largest = 0.0f64;
    let mut quiet = 0;
    for (n, slot) in out.iter_mut().enumerate() {
        if n > 0 {
            p = p * ah / n as f64;
        }
        let v = norm1(&p);
        if !v.is_finite() {
            return Err(VehicleError::Numerical(
                "contact: the Taylor bound of a contact state overflows; use a higher sample rate",
            ));
        }
        *slot = v;
        largest = largest.max(v);
        if n > 4 && v <= largest / 1.152_921_504_606_847e18 {
            quiet += 1;
            if quiet >= 2 {
                break;
            }
        } else {
            quiet = 0;
        }
    }
    Ok(out)
}

/// Taylor coefficients of the exact solution over one segment (scaled time).
#[derive(Debug, Clone)]
pub(super) struct Taylor<const S: usize> {
    /// `d_n / n!` for `n < MAX_TERMS` (scaled time).
    pub(super) c: [[f64; S]; MAX_TERMS],
    /// Number of terms in use.
    pub(super) n: usize,
}

/// `1/j` for `j = 0..=MAX_TERMS` (`INV[0]` unused).
const INV: [f64; MAX_TERMS + 1] = {
    let mut inv = [0.0; MAX_TERMS + 1];
    let mut j = 1;
    while j <= MAX_TERMS {
        inv[j] = 1.0 / j as f64;
        j += 1;
    }
    inv
};

impl<const S: usize> Taylor<S> {
    /// An empty table.
    pub(super) fn new() -> Self {
        Taylor {
            c: [[0.0; S]; MAX_TERMS],
            n: 0,
        }
    }

    /// `y(r) = sum d_n r^n / n!` (Horner with the multipliers `r / n`).
    #[inline(always)]
    pub(super) fn eval(&self, r: f64) -> [f64; S] {
        let mut acc = [0.0; S];
        for (k, c) in self.c.iter().enumerate().take(self.n).rev() {
            let m = r * INV.get(k + 1).copied().unwrap_or(0.0);
            for (a, ck) in acc.iter_mut().zip(c) {
                *a = f64::mul_add(*a, m, *ck);
            }
        }
        acc
    }

    /// `y(r)` at `K` points (each bit-identical to [`Taylor::eval`]).
    #[inline(always)]
    pub(super) fn eval_many<const K: usize>(&self, r: &[f64; K]) -> [[f64; S]; K] {
        r.map(|rp| self.eval(rp))
    }

    /// `y(r)` (bit-identical to [`Taylor::eval`]) and `dy/dr` (`sum d_{n+1} r^n / n!`).
    #[inline(always)]
    pub(super) fn eval_d(&self, r: f64) -> ([f64; S], [f64; S]) {
        let mut acc = [0.0; S];
        let mut der = [0.0; S];
        let mut above: Option<&[f64; S]> = None;
        for (k, c) in self.c.iter().enumerate().take(self.n).rev() {
            let m = r * INV.get(k + 1).copied().unwrap_or(0.0);
            if let Some(next) = above {
                for (dk, ck) in der.iter_mut().zip(next) {
                    *dk = f64::mul_add(*dk, m, *ck);
                }
            }
            for (ak, ck) in acc.iter_mut().zip(c) {
                *ak = f64::mul_add(*ak, m, *ck);
            }
            above = Some(c);
        }
        (acc, der)
    }
}

/// Road input and its time derivative at `x` [s] of a cubic `b0 + b1 x + b2 x^2 + b3 x^3`.
#[inline(always)]
pub(super) fn input_at(b: &[f64; 4], x: f64) -> (f64, f64) {
    let [b0, b1, b2, b3] = *b;
    (
        b3.mul_add(x, b2).mul_add(x, b1).mul_add(x, b0),
        (3.0 * b3).mul_add(x, 2.0 * b2).mul_add(x, b1),
    )
}

/// The cubic re-centred at `x`: coefficients of `p(x + u)` in `u`.
#[inline(always)]
pub(super) fn recentre<const W: usize>(cubic: &[[f64; 4]; W], x: f64) -> [[f64; 4]; W] {
    let mut out = [[0.0; 4]; W];
    for (o, c) in out.iter_mut().zip(cubic) {
        let (v, d) = input_at(c, x);
        *o = [v, d, (3.0 * c[3]).mul_add(x, c[2]), c[3]];
    }
    out
}

/// `(q, q')` of every tire at `x` [s] from the segment start.
#[inline(always)]
pub(super) fn inputs<const W: usize>(b: &[[f64; 4]; W], x: f64) -> [(f64, f64); W] {
    let mut out = [(0.0, 0.0); W];
    for (o, bi) in out.iter_mut().zip(b) {
        *o = input_at(bi, x);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recentred_cubic_is_the_same_cubic() {
        let c = [0.3, -1.2, 4.0, 7.5];
        let x = 0.0031;
        let b = recentre(&[c], x);
        for u in [0.0, 0.001, 0.002] {
            let (v0, d0) = input_at(&c, x + u);
            let (v1, d1) = input_at(&b[0], u);
            assert!((v0 - v1).abs() < 1e-15 && (d0 - d1).abs() < 1e-14);
        }
    }
}
