//! The few distributions the quality figures need, computed here so that `calib` stays free
//! of I/O and of extra dependencies: the chi-square survival function (p-values of touch
//! tests and of the residual noise), and the 95% radius of a 3D Gaussian displacement (the
//! bound at a check point), which is a quantile of a generalised chi-square.

use nalgebra::{Matrix3, SymmetricEigen};

/// The two-sided 95% quantile of the standard normal: a 95% half-width is this many sigma.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The 95% quantile of χ²₁ (1.96²).
const CHI2_1_95: f64 = 3.841_458_820_694_124;

/// The 95% quantile of χ²₃.
const CHI2_3_95: f64 = 7.814_727_903_251_178;

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms: about 15 significant digits).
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
        // Reflection: Γ(x) Γ(1 - x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).abs().ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = C[0];
    for (k, c) in C.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    0.5 * std::f64::consts::TAU.ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// The regularised upper incomplete gamma function Q(a, x) = Γ(a, x) / Γ(a).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let front = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        // Series for P(a, x).
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        (1.0 - sum * front).max(0.0)
    } else {
        // Continued fraction for Q(a, x) (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let step = d * c;
            h *= step;
            if (step - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).clamp(0.0, 1.0)
    }
}

/// P(χ²_k > x): the p-value of a chi-square statistic with `k` degrees of freedom.
pub fn chi2_sf(k: f64, x: f64) -> f64 {
    gamma_q(k / 2.0, x / 2.0)
}

/// P(χ²_k ≤ x).
pub fn chi2_cdf(k: f64, x: f64) -> f64 {
    1.0 - chi2_sf(k, x)
}

/// The median of χ²_k for k = 1, 2, 3 (a robust scale divides by it), else the
/// Wilson-Hilferty approximation.
pub fn chi2_median(k: usize) -> f64 {
    match k {
        1 => 0.454_936_423_119_572_8,
        2 => 2.0 * std::f64::consts::LN_2,
        3 => 2.365_973_884_375_338,
        _ => {
            let k = k as f64;
            k * (1.0 - 2.0 / (9.0 * k)).powi(3)
        }
    }
}

/// The nodes and weights of n-point Gauss-Legendre quadrature on [0, 1].
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // Newton on P_n from the Chebyshev-like first guess.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let k = k as f64;
                let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / derivative;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
        out.push(((x + 1.0) / 2.0, w / 2.0));
    }
    out
}

/// Gauss-Legendre nodes along the largest axis and around the other two.
const AXIS_NODES: usize = 32;
const ANGLE_NODES: usize = 16;

/// The quadrature of [`norm_cdf`]: its nodes, computed once per quantile.
struct Quadrature {
    axis: Vec<(f64, f64)>,
    angle: Vec<(f64, f64)>,
}

impl Quadrature {
    fn new() -> Self {
        Self {
            axis: gauss_legendre(AXIS_NODES),
            angle: gauss_legendre(ANGLE_NODES),
        }
    }

    /// P(λ₁z₁² + λ₂z₂² + λ₃z₃² ≤ q) for eigenvalues sorted largest first.
    ///
    /// Given z₁, the rest is a 2D Gaussian whose radius in polar coordinates is
    /// exponential: P(λ₂z₂² + λ₃z₃² ≤ s) = (2/π) ∫₀^{π/2} 1 - exp(-s / 2w(θ)) dθ with
    /// w = λ₂cos²θ + λ₃sin²θ. The outer integral runs over |z₁| ≤ √(q/λ₁), where the
    /// integrand is smooth and vanishes at the ends; both by Gauss-Legendre.
    fn cdf(&self, l: &[f64; 3], q: f64) -> f64 {
        if q <= 0.0 {
            return 0.0;
        }
        let a = (q / l[0]).sqrt();
        let half_pi = std::f64::consts::FRAC_PI_2;
        let density = (2.0 / std::f64::consts::PI).sqrt(); // two sides of the normal
        let mut sum = 0.0;
        for &(t, wt) in &self.axis {
            // z₁ = a sin τ: the square-root edge of the inner probability at |z₁| = a
            // becomes smooth, s = q cos²τ.
            let (sin, cos) = (t * half_pi).sin_cos();
            let z = a * sin;
            let s = q * cos * cos;
            let wt = wt * half_pi * cos;
            let mut inner = 0.0;
            for &(u, wu) in &self.angle {
                let (sin, cos) = (u * half_pi).sin_cos();
                let w = l[1] * cos * cos + l[2] * sin * sin;
                inner += wu
                    * if w > 0.0 {
                        1.0 - (-s / (2.0 * w)).exp()
                    } else {
                        1.0
                    };
            }
            sum += wt * density * (-z * z / 2.0).exp() * inner;
        }
        sum * a
    }
}

/// Eigenvalues, clamped at zero, largest first.
fn sorted(values: [f64; 3]) -> [f64; 3] {
    let mut l = values.map(|v| v.max(0.0));
    l.sort_by(|a, b| b.total_cmp(a));
    l
}

/// P(|x| ≤ r) for x ~ N(0, C) in 3D, where `values` are the eigenvalues of C.
pub fn norm_cdf(values: [f64; 3], r: f64) -> f64 {
    let l = sorted(values);
    if l[0] == 0.0 {
        return if r >= 0.0 { 1.0 } else { 0.0 };
    }
    Quadrature::new().cdf(&l, r * r)
}

/// The radius that holds a 3D Gaussian displacement with covariance `c` with probability
/// `p` (the 95% bound at a check point for p = 0.95).
///
/// Found by regula falsi (Illinois) between the bounds that a single and three equal
/// eigenvalues give: r² lies in [χ²₁(p) λ_max, χ²₃(p) λ_max].
pub fn norm_quantile(c: &Matrix3<f64>, p: f64) -> f64 {
    let values = SymmetricEigen::new(*c).eigenvalues;
    let l = sorted([values[0], values[1], values[2]]);
    if l[0] <= 0.0 {
        return 0.0;
    }
    let quadrature = Quadrature::new();
    let f = |r2: f64| quadrature.cdf(&l, r2) - p;
    let (one, three) = if p == 0.95 {
        (CHI2_1_95, CHI2_3_95)
    } else {
        (quantile_chi2(1.0, p), quantile_chi2(3.0, p))
    };
    let (mut a, mut b) = (l[0] * one, l[0] * three);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa >= 0.0 {
        return a.sqrt();
    }
    if fb <= 0.0 {
        return b.sqrt();
    }
    let mut side = 0;
    for _ in 0..100 {
        let x = b - fb * (b - a) / (fb - fa);
        let fx = f(x);
        if fx.abs() < 1e-13 || (b - a).abs() < 1e-13 * b {
            return x.sqrt();
        }
        if fx * fb > 0.0 {
            b = x;
            fb = fx;
            if side == 1 {
                fa /= 2.0;
            }
            side = 1;
        } else {
            a = x;
            fa = fx;
            if side == -1 {
                fb /= 2.0;
            }
            side = -1;
        }
    }
    ((a + b) / 2.0).sqrt()
}

/// The p-quantile of χ²_k, by bisection on the CDF.
pub fn quantile_chi2(k: f64, p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, k.max(1.0));
    while chi2_cdf(k, hi) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = (lo + hi) / 2.0;
        if chi2_cdf(k, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 * hi {
            break;
        }
    }
    (lo + hi) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_and_chi_square_match_tables() {
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-14);
        assert!((ln_gamma(10.0) - 362_880f64.ln()).abs() < 1e-12);
        // χ² quantiles of the tables.
        assert!((chi2_sf(1.0, 3.841_458_820_694_124) - 0.05).abs() < 1e-12);
        assert!((chi2_sf(3.0, 7.814_727_903_251_178) - 0.05).abs() < 1e-12);
        assert!((chi2_sf(10.0, 23.209_251_158_954_356) - 0.01).abs() < 1e-12);
        assert!((chi2_sf(2.0, 4.0) - (-2.0f64).exp()).abs() < 1e-14);
        assert!((quantile_chi2(3.0, 0.95) - 7.814_727_903_251_178).abs() < 1e-9);
        for k in 1..=3 {
            assert!((chi2_cdf(k as f64, chi2_median(k)) - 0.5).abs() < 1e-12);
        }
        // Normal two-sided 95%: P(z² ≤ 1.96²) = 0.95.
        assert!((chi2_cdf(1.0, Z95 * Z95) - 0.95).abs() < 1e-14);
    }

    #[test]
    fn norm_quantile_matches_the_special_cases() {
        let r = |d: [f64; 3]| norm_quantile(&Matrix3::from_diagonal(&d.into()), 0.95);
        // One axis: the normal's 1.96; three equal: √χ²₃(0.95); two equal: √χ²₂(0.95).
        assert!(
            (r([1.0, 0.0, 0.0]) - Z95).abs() < 1e-9,
            "{}",
            r([1.0, 0.0, 0.0])
        );
        assert!((r([4.0, 4.0, 4.0]) - 2.0 * 7.814_727_903_251_178f64.sqrt()).abs() < 1e-9);
        // Rank 2 is the hardest case for the quadrature: 1e-7 in r.
        let two = r([0.0, 1.0, 1.0]);
        assert!(
            (two - 5.991_464_547_107_979f64.sqrt()).abs() < 1e-7,
            "{two}"
        );
        // In between: between the one-axis and the three-axis bounds.
        let mixed = r([1.0, 0.3, 0.01]);
        assert!(mixed > Z95 && mixed < 7.8148f64.sqrt());
    }

    /// An independent formula: with z = ρu (u uniform on the sphere, ρ² ~ χ²₃),
    /// P(Σλz² ≤ q) is the mean over the sphere of F_χ²₃(q / Σλu²).
    fn sphere_cdf(l: [f64; 3], q: f64) -> f64 {
        let (nc, np) = (400, 200);
        let mut sum = 0.0;
        for i in 0..nc {
            let c = (i as f64 + 0.5) / nc as f64;
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::FRAC_PI_2;
                let w = l[0] * c * c
                    + (1.0 - c * c) * (l[1] * phi.cos().powi(2) + l[2] * phi.sin().powi(2));
                sum += chi2_cdf(3.0, q / w);
            }
        }
        sum / (nc * np) as f64
    }

    #[test]
    fn norm_cdf_agrees_with_the_sphere_formula() {
        for l in [
            [1.0, 0.3, 0.01],
            [2.0, 1.5, 1.0],
            [1.0, 0.02, 0.01],
            [5.0, 5.0, 0.1],
        ] {
            for q in [0.5, 2.0, 4.0, 8.0] {
                let a = Quadrature::new().cdf(&l, q);
                let b = sphere_cdf(l, q);
                assert!((a - b).abs() < 2e-6, "{l:?} {q}: {a} vs {b}");
            }
        }
    }
}
