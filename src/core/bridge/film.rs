//! Liquid film on a particle (validation/models.md section 5): a uniform shell of volume `L` on a sphere of
//! radius `r`. Negative liquid counts as none.

use std::f64::consts::PI;

/// `h = cbrt(3 L/(4 pi) + r^3) - r`, written as `(a^3 - r^3)/(a^2 + a r + r^2)` so thin films
/// keep full precision.
pub fn thickness(r: f64, liquid: f64) -> f64 {
    let shell = 3.0 * liquid.max(0.0) / (4.0 * PI);
    let a = (shell + r * r * r).cbrt();
    let denominator = a * a + a * r + r * r;
    if denominator > 0.0 {
        shell / denominator
    } else {
        a - r
    }
}

/// The liquid volume of a film of thickness `h`: `(4 pi/3)((r + h)^3 - r^3)`.
pub fn liquid_for_thickness(r: f64, h: f64) -> f64 {
    let h = h.max(0.0);
    4.0 * PI / 3.0 * h * (3.0 * r * r + 3.0 * r * h + h * h)
}

/// The film thickness that puts `total` liquid volume on particles of these radii (one
/// thickness for all, validation/models.md section 5), by bisection on the monotone film volume.
pub fn uniform_film(radii: &[f64], total: f64) -> f64 {
    let volume = |h: f64| {
        radii
            .iter()
            .map(|&r| liquid_for_thickness(r, h))
            .sum::<f64>()
    };
    let (mut lo, mut hi) = (0.0, radii.iter().copied().fold(0.0, f64::max).max(1e-6));
    while volume(hi) < total {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if volume(mid) < total {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
