//! Uncertainty for every reported number (SPEC section 3 asks for it; the paper gave none):
//!
//! - a rate k/n (OSR, AR): the Wilson score interval, which stays inside [0, 1] and behaves
//!   at 0/n and n/n, unlike the normal approximation:
//!   centre = (p + z^2/2n) / (1 + z^2/n), half width = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n);
//! - a mean of per-trial values (times, rounds, the per-trial CGPU forms, the squared count
//!   error under PA): the Student t interval, mean +- t_{0.975, n-1} s / sqrt(n).
//!
//! Means are summed in `Moments`, exactly: each value as an integer X = x 2^64 (exact for
//! |x| >= 2^-11, rounded at 2^-64 below), the X in an i128 and the X^2 in 256 bits, so the
//! mean and the variance do not depend on the order the values came in and lose nothing to
//! cancellation (constant values have variance 0, not rounding noise). A results dataset read
//! shard by shard and part by part therefore gives bitwise the same metrics as the unsharded
//! run, and the whole summary streams in one pass with a few integers per cell. (A bootstrap
//! would need every trial of a cell in memory and in a fixed order; the t interval needs
//! neither.)
//!
//! The t quantile comes from the regularized incomplete beta function (Lentz's continued
//! fraction, as in Numerical Recipes' `betacf`) and bisection; it agrees with tables to 1e-9.

/// the 0.975 quantile of the standard normal: two-sided 95%
pub const Z95: f64 = 1.959_963_984_540_054;

/// fixed-point scale of `Moments`: values are held as integers of 2^-64
const SCALE: f64 = 18_446_744_073_709_551_616.0; // 2^64
/// values of 2^30 (1.07e9) and more in magnitude are not summed (X would pass 2^94, and the
/// sums of up to 2^32 of them overflow); they make the mean NaN
const MOMENTS_LIMIT: f64 = 1_073_741_824.0;

/// A value with a two-sided 95% interval; the ends are NaN where no interval exists (no
/// samples, or one sample for a t interval).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    /// samples the estimate rests on
    pub n: usize,
}

impl Estimate {
    pub const fn undefined(n: usize) -> Estimate {
        Estimate { value: f64::NAN, lo: f64::NAN, hi: f64::NAN, n }
    }

    /// a value known exactly (lo = hi = value)
    pub fn exact(value: f64, n: usize) -> Estimate {
        Estimate { value, lo: value, hi: value, n }
    }

    pub fn is_defined(&self) -> bool {
        self.value.is_finite()
    }

    /// The estimate of a quantity that cannot be negative: the interval stops at 0.
    pub fn non_negative(self) -> Estimate {
        // (`f64::max` would turn a NaN end, no interval, into 0)
        Estimate { lo: if self.lo < 0.0 { 0.0 } else { self.lo }, ..self }
    }

    /// The square root of a non-negative estimate, its interval ends square-rooted (an
    /// interval of a mean square becomes one of its root).
    pub fn sqrt(self) -> Estimate {
        let lo = if self.lo < 0.0 { 0.0 } else { self.lo };
        Estimate { value: self.value.sqrt(), lo: lo.sqrt(), hi: self.hi.sqrt(), n: self.n }
    }
}

/// The Wilson score interval of `successes` out of `n` at normal quantile `z` (`Z95`).
pub fn wilson(successes: usize, n: usize, z: f64) -> Estimate {
    if n == 0 {
        return Estimate::undefined(0);
    }
    let (k, nf) = (successes as f64, n as f64);
    let p = k / nf;
    let z2 = z * z;
    let denom = 1.0 + z2 / nf;
    let centre = (p + z2 / (2.0 * nf)) / denom;
    let half = z * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / denom;
    // at 0/n and n/n an end is exactly 0 or 1; rounding would leave it a hair inside
    let lo = if successes == 0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if successes == n { 1.0 } else { (centre + half).min(1.0) };
    Estimate { value: p, lo, hi, n }
}

/// Running count, sum and sum of squares of values, exact and order-independent (see the top
/// of this file), for means with t intervals.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Moments {
    n: u64,
    /// sum of X = x 2^64
    sum: i128,
    /// sum of X^2
    sum_sq: U256,
    /// values that were not finite or too large (they make every result NaN)
    bad: u64,
}

impl Moments {
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        if !x.is_finite() || x.abs() >= MOMENTS_LIMIT {
            self.bad += 1;
            return;
        }
        // x 2^64 is exact in f64 (a power of two), its rounding the only one
        let big = (x * SCALE).round() as i128;
        self.sum += big;
        self.sum_sq = self.sum_sq.add(U256::square(big.unsigned_abs()));
    }

    /// values pushed
    pub fn n(&self) -> u64 {
        self.n
    }

    /// the mean; NaN without values or with a bad one
    pub fn mean(&self) -> f64 {
        if self.n == 0 || self.bad > 0 {
            f64::NAN
        } else {
            self.sum as f64 / SCALE / self.n as f64
        }
    }

    /// the sample variance, (n sum X^2 - (sum X)^2) / (n (n - 1)) / 2^128 with the bracket
    /// computed exactly; NaN below two values
    pub fn variance(&self) -> f64 {
        if self.n < 2 || self.bad > 0 {
            return f64::NAN;
        }
        let spread = self.sum_sq.mul_u64(self.n).sub(U256::square(self.sum.unsigned_abs()));
        let n = self.n as f64;
        spread.to_f64() / SCALE / SCALE / (n * (n - 1.0))
    }

    /// The mean with its Student t 95% interval (ends NaN below two values).
    pub fn estimate(&self) -> Estimate {
        self.scaled(1.0)
    }

    /// The mean of the values times `c`, with its t interval: a per-trial value divided by a
    /// constant known only at the end (t_SOG, t_sopt) without summing the values again.
    pub fn scaled(&self, c: f64) -> Estimate {
        let n = self.n as usize;
        let mean = self.mean() * c;
        if n < 2 || !mean.is_finite() {
            return Estimate { value: mean, lo: f64::NAN, hi: f64::NAN, n };
        }
        let half = t_quantile(0.975, (n - 1) as f64) * (self.variance() / n as f64).sqrt() * c.abs();
        Estimate { value: mean, lo: mean - half, hi: mean + half, n }
    }
}

/// The mean with its Student t 95% interval (summed as `Moments` sums).
pub fn mean_t(values: &[f64]) -> Estimate {
    let mut m = Moments::default();
    values.iter().for_each(|&v| m.push(v));
    m.estimate()
}

/// The p quantile of Student's t with `df` degrees of freedom (p in (0, 1)).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, df);
    }
    // bisection on the CDF over [0, hi], hi doubled until it brackets the quantile
    let mut hi = 1.0;
    while t_cdf(hi, df) < p {
        hi *= 2.0;
        if hi > 1e12 {
            return f64::INFINITY;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Student's t CDF: for t >= 0, 1 - I_x(df/2, 1/2) / 2 with x = df / (df + t^2).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    let x = df / (df + t * t);
    let tail = 0.5 * incomplete_beta(0.5 * df, 0.5, x);
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The regularized incomplete beta function I_x(a, b).
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    // the continued fraction converges fast for x < (a + 1) / (a + b + 2); use the symmetry
    // I_x(a, b) = 1 - I_{1-x}(b, a) otherwise
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        // even step
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        // odd step
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, nine coefficients; relative error below 1e-14).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x)
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        sum += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// An unsigned 256-bit integer, as much of one as `Moments` needs.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
struct U256 {
    hi: u128,
    lo: u128,
}

impl U256 {
    /// a * b in full
    fn mul_u128(a: u128, b: u128) -> U256 {
        const MASK: u128 = u64::MAX as u128;
        let (a1, a0, b1, b0) = (a >> 64, a & MASK, b >> 64, b & MASK);
        let (p00, p01, p10, p11) = (a0 * b0, a0 * b1, a1 * b0, a1 * b1);
        // the middle products straddle the two halves
        let mid = (p00 >> 64) + (p01 & MASK) + (p10 & MASK);
        let lo = (p00 & MASK) | (mid << 64);
        let hi = p11 + (p01 >> 64) + (p10 >> 64) + (mid >> 64);
        U256 { hi, lo }
    }

    fn square(a: u128) -> U256 {
        U256::mul_u128(a, a)
    }

    fn add(self, o: U256) -> U256 {
        let (lo, carry) = self.lo.overflowing_add(o.lo);
        U256 { hi: self.hi + o.hi + carry as u128, lo }
    }

    /// self - o, for self >= o
    fn sub(self, o: U256) -> U256 {
        let (lo, borrow) = self.lo.overflowing_sub(o.lo);
        U256 { hi: self.hi - o.hi - borrow as u128, lo }
    }

    fn mul_u64(self, m: u64) -> U256 {
        let low = U256::mul_u128(self.lo, m as u128);
        U256 { hi: self.hi * m as u128 + low.hi, lo: low.lo }
    }

    fn to_f64(self) -> f64 {
        self.hi as f64 * SCALE * SCALE + self.lo as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_factorials() {
        for (n, f) in [(1.0, 1.0), (2.0, 1.0), (5.0, 24.0), (10.0, 362_880.0)] {
            assert!((ln_gamma(n) - f64::ln(f)).abs() < 1e-12, "{n}");
        }
        // Gamma(1/2) = sqrt(pi)
        assert!((ln_gamma(0.5) - 0.5 * std::f64::consts::PI.ln()).abs() < 1e-12);
    }

    #[test]
    fn t_quantiles_match_tables() {
        for (df, q) in [(1.0, 12.706_204_736), (2.0, 4.302_652_730), (9.0, 2.262_157_163), (29.0, 2.045_229_642), (99.0, 1.984_216_952)] {
            let t = t_quantile(0.975, df);
            assert!((t - q).abs() < 1e-8, "df {df}: {t} vs {q}");
        }
        assert!((t_quantile(0.975, 1e7) - Z95).abs() < 1e-6);
        assert!((t_quantile(0.025, 9.0) + 2.262_157_163).abs() < 1e-8);
    }

    #[test]
    fn u256_products_and_differences() {
        // (2^94 + 3)^2 = 2^188 + 6 2^94 + 9
        let a = (1u128 << 94) + 3;
        let sq = U256::square(a);
        assert_eq!(sq, U256 { hi: 1 << 60, lo: (6u128 << 94) + 9 });
        assert_eq!(U256::mul_u128(u128::MAX, u128::MAX), U256 { hi: u128::MAX - 1, lo: 1 });
        assert_eq!(sq.mul_u64(3).sub(sq).sub(sq), sq);
        assert_eq!(U256 { hi: 1, lo: 0 }.sub(U256 { hi: 0, lo: 1 }), U256 { hi: 0, lo: u128::MAX });
    }

    #[test]
    fn moments_sum_exactly_in_any_order() {
        let mut m = Moments::default();
        [1.0, 2.0, 3.0, 4.0].iter().for_each(|&x| m.push(x));
        assert_eq!(m.mean(), 2.5);
        assert!((m.variance() - 5.0 / 3.0).abs() < 1e-12);
        let e = m.estimate();
        let half = t_quantile(0.975, 3.0) * (5.0f64 / 3.0 / 4.0).sqrt();
        assert!((e.lo - (2.5 - half)).abs() < 1e-12 && (e.hi - (2.5 + half)).abs() < 1e-12, "{e:?}");
        // scaling the mean scales the interval
        let s = m.scaled(0.5);
        assert!((s.value - 1.25).abs() < 1e-15 && (s.hi - 0.5 * e.hi).abs() < 1e-12);
        // the order of the values does not change a bit of the result (a float sum would)
        let xs: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1013) as f64 * 0.001_234_567).collect();
        let (mut a, mut b) = (Moments::default(), Moments::default());
        xs.iter().for_each(|&x| a.push(x));
        xs.iter().rev().for_each(|&x| b.push(x));
        assert_eq!(a, b);
        assert_eq!((a.mean().to_bits(), a.variance().to_bits()), (b.mean().to_bits(), b.variance().to_bits()));
        // constant values: no spread at all, exact means of values a float sum would round
        let mut c = Moments::default();
        (0..40).for_each(|_| c.push(1.0 / 3.0));
        assert_eq!((c.mean(), c.variance()), (1.0 / 3.0, 0.0));
        let mut tenths = Moments::default();
        (0..10).for_each(|_| tenths.push(0.1));
        assert_eq!(tenths.mean(), 0.1);
        // large and small values together: the variance of {1e8, 1e8 + 1e-6} is 5e-13
        let mut wide = Moments::default();
        [1e8, 1e8 + 1e-6].iter().for_each(|&x| wide.push(x));
        let expect = ((1e8 + 1e-6) - 1e8f64).powi(2) / 2.0;
        assert!((wide.variance() - expect).abs() < 1e-9 * expect, "{} vs {expect}", wide.variance());
        // a value that cannot be summed makes the mean undefined, not wrong
        a.push(f64::NAN);
        assert!(a.mean().is_nan() && !a.estimate().is_defined());
    }
}
