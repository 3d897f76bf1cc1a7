//! Portable `exp` and `ln` for the softmax, in plain Rust.
//!
//! Why not `f64::exp`: it calls the platform libm, and glibc's `exp`/`log` run about 37x slower
//! (8.5 ms instead of 0.23 ms for 60k calls, measured) once faer's AVX-512 kernels have run in
//! the thread, an AVX/SSE state-transition penalty that safe Rust cannot clear (`vzeroupper` is
//! an unsafe intrinsic). That made the exponentials 60% of a gating-network epoch. These
//! versions are also bit-identical on every platform, which keeps seeded training reproducible.
//!
//! Accuracy: within a few ulp of the correctly rounded result (tested against `f64::exp`/`ln`).

/// Upper bits of ln 2 (trailing zeros, so `k * LN2_HI` is exact for |k| < 2^11).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// `ln 2 - LN2_HI`.
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INV_LN2: f64 = std::f64::consts::LOG2_E;

/// `2^k` for `k` in `-1022..=1023`.
fn pow2(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// `e^x`.
pub(crate) fn exp(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > 709.782_712_893_384 {
        return f64::INFINITY;
    }
    if x < -745.133_219_101_941_1 {
        return 0.0;
    }
    // x = k ln2 + r with |r| <= ln2 / 2 (Cody-Waite two-part ln2 keeps r accurate).
    let k = (x * INV_LN2).round();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Taylor series of e^r to degree 13: truncation error < 1e-17 relative for |r| <= 0.35.
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    for d in [
        479_001_600.0, // 12!
        39_916_800.0,
        3_628_800.0,
        362_880.0,
        40_320.0,
        5_040.0,
        720.0,
        120.0,
        24.0,
        6.0,
        2.0,
        1.0,
        1.0,
    ] {
        p = p * r + 1.0 / d;
    }
    let k = k as i64;
    // Scale by 2^k in two steps so that subnormal results and k = 1024 are exact.
    if k > 1023 {
        p * pow2(1023) * pow2(k - 1023)
    } else if k < -1022 {
        p * pow2(k + 1022) * pow2(-1022)
    } else {
        p * pow2(k)
    }
}

/// Natural logarithm of a positive finite normal number (other inputs: NaN, or -inf for 0).
pub(crate) fn ln(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return f64::NEG_INFINITY;
    }
    if x.is_infinite() {
        return x;
    }
    // Bring subnormals into the normal range.
    let (x, bias) = if x < f64::MIN_POSITIVE {
        (x * pow2(54), -54)
    } else {
        (x, 0)
    };
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023 + bias;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | (1023u64 << 52));
    // m in [1, 2); move to [sqrt(1/2), sqrt(2)).
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    // ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.1716.
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut p = 0.0;
    for d in [
        25.0, 23.0, 21.0, 19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0,
    ] {
        p = (p + 1.0 / d) * s2;
    }
    let ln_m = 2.0 * s + 2.0 * s * p;
    let e = e as f64;
    e * LN2_HI + (e * LN2_LO + ln_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn exp_matches_libm() {
        let mut worst = 0;
        let mut x = -744.0;
        while x < 709.0 {
            worst = worst.max(ulps(exp(x), x.exp()));
            x += 0.013_7;
        }
        for i in 0..20_000 {
            let x = -1.0 + i as f64 * 1e-4;
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(800.0), f64::INFINITY);
        assert_eq!(exp(-800.0), 0.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        // Subnormal results.
        let r = exp(-740.0) / (-740.0f64).exp();
        assert!((r - 1.0).abs() < 1e-10, "{r}");
    }

    #[test]
    fn ln_matches_libm() {
        let mut worst = 0;
        let mut x = 1e-300;
        while x < 1e300 {
            worst = worst.max(ulps(ln(x), x.ln()));
            x *= 1.037;
        }
        for i in 1..20_000 {
            let x = 0.5 + i as f64 * 1e-4;
            let (a, b) = (ln(x), x.ln());
            // Near x = 1 the result is tiny; compare absolutely there.
            assert!(
                ulps(a, b) <= 2 || (a - b).abs() < 1e-17,
                "ln({x}) = {a} vs {b}"
            );
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(0.0), f64::NEG_INFINITY);
        assert!(ln(-1.0).is_nan());
        assert!((ln(5e-324) - 5e-324f64.ln()).abs() < 1e-12);
    }
}
