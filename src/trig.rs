//! Fast trigonometry for the hot paths: the joints of a forward kinematics evaluation
//! ([`crate::kinematics`]) and the Euler angles of every vendor pose ([`crate::pose`], which
//! [`crate::apply`] runs a million times for a path). Pure arithmetic on `f64`, `std` only, so
//! that every layer may use it.
//!
//! Only `sin_cos` is here: it shares one argument reduction between the two functions, which
//! `std` cannot. An `atan2` by the same means (a table of 33 arcs per octant, within 1 ulp) was
//! measured no faster than the C library's on this machine (15 ns each), so poses keep
//! `f64::atan2`.
//!
//! `sin_cos`: the angle is reduced to `r ∈ [−π/4, π/4]` by the nearest multiple of π/2
//! (Cody–Waite, π/2 in three parts whose first two products with the multiple are exact), then
//! both functions are their Taylor series to degree 17/18 (evaluated by Estrin's scheme), whose truncation error
//! there (< 1e-19) is below rounding. Accuracy: within 2 ulp of the correctly rounded result
//! (tested against `std`); angles beyond ±2¹⁹ rad, NaN and infinities go to `f64::sin_cos`.

/// π/2 in three parts: the first two have 33 significant bits, so `n · part` is exact for
/// `|n| < 2²⁰`; the third is the rest, rounded.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // 1.5707963267341256
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000); // 6.077100506303966e-11
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E03_7073); // 2.0222662487959506e-21
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// Adding and subtracting this rounds a number below 2⁵¹ to an integer (ties to even).
const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
/// Largest angle reduced here; beyond, `n` could exceed 2²⁰ and the products stop being exact.
const MAX_FAST: f64 = 524_288.0; // 2¹⁹

/// `(sin r − r) / r³` as a polynomial in `z = r²`: Taylor coefficients `(−1)ᵏ / (2k+3)!`.
const SIN: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];

/// `(cos r − 1 + r²/2) / r⁴` as a polynomial in `z = r²`: `(−1)ᵏ / (2k+4)!`.
const COS: [f64; 8] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
];

/// `c₀ + c₁z + … + c₇z⁷` by Estrin's scheme (pairs in parallel: a short dependency chain).
#[inline(always)]
fn estrin(c: &[f64; 8], z: f64, z2: f64, z4: f64) -> f64 {
    let pair = |i: usize| c[i] + c[i + 1] * z;
    (pair(0) + pair(2) * z2) + z4 * (pair(4) + pair(6) * z2)
}

/// `(sin x, cos x)`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Written so that NaN takes the fallback too.
    if x.abs().partial_cmp(&MAX_FAST) != Some(std::cmp::Ordering::Less) {
        return x.sin_cos();
    }
    let n = (x * FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
    let z = r * r;
    let (z2, z4) = (z * z, (z * z) * (z * z));
    let sin = r + (r * z) * estrin(&SIN, z, z2, z4);
    let cos = (1.0 - 0.5 * z) + z2 * estrin(&COS, z, z2, z4);
    match (n as i64) & 3 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of the larger magnitude of the two (at least
    /// `EPSILON`, so that values near zero are compared finely but not absurdly so).
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = a.abs().max(b.abs()).max(f64::EPSILON);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    /// Checks one angle; returns the larger ulp distance from `std` of the two.
    fn check(x: f64) -> f64 {
        let (s, c) = sin_cos(x);
        let (es, ec) = x.sin_cos();
        assert!(ulps(s, es) <= 2.0, "sin({x:e}) = {s:e}, std {es:e}");
        assert!(ulps(c, ec) <= 2.0, "cos({x:e}) = {c:e}, std {ec:e}");
        ulps(s, es).max(ulps(c, ec))
    }

    #[test]
    fn constants_are_pi_over_two() {
        // The first two parts have 33 significant bits (21 trailing zero bits).
        assert!(PIO2_1.to_bits().trailing_zeros() >= 21 && PIO2_2.to_bits().trailing_zeros() >= 21);
        assert_eq!(PIO2_1 + PIO2_2, std::f64::consts::FRAC_PI_2);
        assert_eq!((PIO2_2 + PIO2_3) + PIO2_1, std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn matches_std_on_a_grid_and_near_multiples_of_half_pi() {
        let (mut x, mut worst) = (-40.0, 0.0f64);
        while x <= 40.0 {
            worst = worst.max(check(x));
            x += 0.000_731;
        }
        eprintln!("largest distance from std on the grid: {worst} ulp");
        for k in -400..=400 {
            let base = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in [-1e-9, -1e-15, 0.0, 1e-15, 1e-9] {
                check(base + d);
            }
            check(f64::from_bits(base.to_bits() + 1));
            check(f64::from_bits(base.to_bits().saturating_sub(1)));
        }
        for x in [0.0, -0.0, 1e-300, 123_456.789, -500_000.0, 524_288.0] {
            check(x);
        }
    }

    #[test]
    fn falls_back_beyond_the_fast_range() {
        for x in [1e6, -3e7, 1e300, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert!(s.to_bits() == es.to_bits() || (s.is_nan() && es.is_nan()));
            assert!(c.to_bits() == ec.to_bits() || (c.is_nan() && ec.is_nan()));
        }
    }
}
