//! `q^k` for a small whole-number exponent, bit for bit what the platform's `f64::powf`
//! (libm `pow`) returns, branch-free so that many of them vectorise.
//!
//! The damage of every rainflow cycle needs `(S_D / S)^k` ([`crate::SnCurve`]), and the
//! slopes in use are whole numbers (3, 5, 9 in EN 1993-1-9 and IIW, Haibach `2k − 1`). libm's
//! `pow` costs ~60 cycles; the damage stage of many locations calls it about once every four
//! samples, so it was a third of the multi-location kernel's time.
//!
//! **How.** `q^k` is computed by square-and-multiply in double-double arithmetic
//! (error-free products by Veltkamp/Dekker splitting, no fused multiply-add, so the same on
//! every ISA): the result `hi + lo` has a relative error below `2^-98`, so `hi` is the
//! correctly rounded `q^k` unless `q^k` lies very close to a rounding midpoint. glibc's (and
//! musl's, the same ARM optimized-routines code) `pow` is accurate to 0.54 ulp (the bound
//! stated in its source), so it returns the correctly rounded value whenever the exact
//! result is more than 0.04 ulp from a midpoint. The fast value is used only when it is
//! more than 1/16 ulp from the midpoint (and the result is not a power of two, where the ulp
//! changes, and far from overflow and underflow); otherwise — about one call in eight — the
//! caller calls `powf` itself. Either way the result is `powf`'s bit for bit (checked
//! against `powf` on millions of random arguments by `val_powi_equals_powf_bitwise`).

/// Veltkamp's splitting constant `2^27 + 1`.
const SPLIT: f64 = 134_217_729.0;

/// The two halves of `a` (26 and 27 significant bits), `a = hi + lo` exactly.
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = SPLIT * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `a · b = p + e` exactly (no overflow or underflow in the ranges admitted by
/// [`powi_fast`]): with `FMA`, `e = fma(a, b, −p)` (to be used only in code compiled with
/// the `fma` target feature); otherwise Dekker's product. Both are exact, so the result
/// does not depend on `FMA`.
#[inline(always)]
fn two_prod_with<const FMA: bool>(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    if FMA {
        return (p, a.mul_add(b, -p));
    }
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, e)
}

/// `a + b = s + e` exactly, for `|a| ≥ |b|`.
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// Double-double product (relative error below `2^-104`).
#[inline(always)]
fn dd_mul_with<const FMA: bool>(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let (p, e) = two_prod_with::<FMA>(a.0, b.0);
    fast_two_sum(p, e + (a.0 * b.1 + a.1 * b.0))
}

/// Largest exponent handled (`k < 2^MAX_BITS`).
pub(crate) const MAX_BITS: u32 = 5;

/// Whether `hi` is `q^k` correctly rounded, provably, given `hi + lo` within `2^-98`
/// relative of `q^k` (see the module docs): more than 1/16 ulp from a rounding midpoint,
/// not a power of two, normal. Written for vectorisation (no branches, 64-bit lanes).
#[inline(always)]
fn certain(hi: f64, lo: f64) -> bool {
    let hb = hi.to_bits();
    // The spacing of the doubles on the side of lo (garbage when hi is not a positive
    // normal number, which is then refused).
    let up = f64::from_bits(hb.wrapping_add(1)) - hi;
    let down = hi - f64::from_bits(hb.wrapping_sub(1));
    let spacing = if lo >= 0.0 { up } else { down };
    // `&` of both comparisons, not `Range::contains` (`&&`): no branch in the lanes.
    #[allow(clippy::manual_range_contains)]
    let normal = (hi >= f64::MIN_POSITIVE) & (hi < f64::INFINITY);
    (hb & ((1 << 52) - 1) != 0) & normal & (lo.abs() < 0.4375 * spacing)
}

/// The bound `B` of [`powi_lanes`]: for `q` in `[1/B, B)` every partial power up to
/// `q^kmax` (and its error term) stays far inside the normal range.
pub(crate) fn bound(kmax: u32) -> f64 {
    let e = (800 / kmax.max(1)).saturating_sub(1).min(1000);
    2f64.powi(e as i32)
}

/// Branch-free `q^k` for `1 ≤ k < 2^NB` and `q` in `[1/b, b)` (`b` from [`bound`] of the
/// largest `k` used): the value and whether it is certainly `powf(q, k)` (if not, the value
/// is to be ignored). `NB − 1` squarings and multiplications by selects, fully unrolled; no
/// branch, so that a loop over independent arguments vectorises.
#[inline(always)]
pub(crate) fn powi_lanes<const NB: u32, const FMA: bool>(q: f64, k: u64, b: f64) -> (f64, bool) {
    let in_range = (q >= 1.0 / b) & (q < b) & (k >= 1) & (k < (1 << NB));
    let mut hi = if k & 1 == 1 { q } else { 1.0 };
    let mut lo = 0.0;
    let mut base = (q, 0.0);
    for i in 1..NB {
        base = dd_mul_with::<FMA>(base, base);
        let m = dd_mul_with::<FMA>((hi, lo), base);
        let take = (k >> i) & 1 == 1;
        hi = if take { m.0 } else { hi };
        lo = if take { m.1 } else { lo };
    }
    (hi, in_range & certain(hi, lo))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha20Rng;

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma")]
    fn lanes_fma(q: f64, k: u64, b: f64) -> (f64, bool) {
        powi_lanes::<MAX_BITS, true>(q, k, b)
    }

    #[test]
    fn val_powi_equals_powf_bitwise() {
        // Independent: the platform's libm pow. 100 000 arguments per exponent 1..=31,
        // log-uniform over 12 decades (the ratios S_D / S of fatigue cycles) and near 1,
        // with and without FMA (where the CPU has it).
        let mut rng = ChaCha20Rng::seed_from_u64(11);
        #[cfg(target_arch = "x86_64")]
        let fma = std::arch::is_x86_feature_detected!("fma");
        let mut certain = 0u64;
        let mut total = 0u64;
        for k in 1..32u64 {
            let b = bound(k as u32);
            for i in 0..100_000 {
                let q = if i % 4 == 0 {
                    1.0 + 1e-3 * (2.0 * rng.random::<f64>() - 1.0)
                } else {
                    10f64.powf(12.0 * rng.random::<f64>() - 6.0)
                };
                let want = q.powf(k as f64).to_bits();
                let (v, ok) = powi_lanes::<MAX_BITS, false>(q, k, b);
                assert!(!ok || v.to_bits() == want, "{q:e}^{k}");
                total += 1;
                certain += u64::from(ok);
                #[cfg(target_arch = "x86_64")]
                if fma {
                    // SAFETY: the CPU has FMA (checked above).
                    let (w, ok2) = unsafe { lanes_fma(q, k, b) };
                    assert!(!ok2 || w.to_bits() == want, "{q:e}^{k} (FMA)");
                    // Both products are exact: the same value and verdict.
                    assert_eq!((w.to_bits(), ok2), (v.to_bits(), ok));
                }
            }
        }
        // About 7 in 8 are certain (the rest lie within 1/16 ulp of a midpoint).
        assert!(certain as f64 > 0.85 * total as f64, "{certain} of {total}");
        // Refused: out of range, exact powers of two, zero, subnormal, infinity, k = 0 or
        // too large.
        let b = bound(5);
        for (q, k) in [
            (2.0, 3),
            (0.5, 5),
            (0.0, 3),
            (1e-310, 3),
            (f64::INFINITY, 3),
            (1e200, 5),
            (1e-200, 5),
            (1.7, 0),
            (1.7, 32),
        ] {
            assert!(!powi_lanes::<MAX_BITS, false>(q, k, b).1, "{q:e}^{k}");
        }
    }
}
