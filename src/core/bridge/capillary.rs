//! Capillary force laws (validation/models.md section 2). Each returns the magnitude along n_ij in newtons,
//! attractive when positive. A gap `<= 0` is evaluated at contact (the force stays at its contact
//! value while the bodies overlap, and a NaN gap counts as contact); a volume `<= 0` (or a
//! non-finite one) or an invalid pair ([`Pair::is_valid`]) gives 0.

use super::tables::TableCell;
use super::{Pair, PairConstants, Partner};
use std::f64::consts::PI;

/// One capillary law. Engines are generic over it so the law is chosen once per scene.
pub trait CapillaryLaw: Clone + Send + Sync + 'static {
    /// What the law derives from a bridge's pair and volume, both fixed over the bridge's
    /// life: engines compute it once per bridge, with the pair's [`Pair::constants`].
    fn volume_terms(&self, _pair: &Pair, _volume: f64) -> VolumeTerms {
        VolumeTerms::None
    }

    /// The force with the bridge's constants at hand (its pair's and this law's
    /// [`CapillaryLaw::volume_terms`]), for a bridge that could form: [`Pair::is_valid`], a
    /// finite volume > 0 and a finite surface tension, which the kernel checks once at
    /// formation instead of at every step.
    fn force_with(
        &self,
        pair: &Pair,
        constants: &PairConstants,
        terms: &VolumeTerms,
        volume: f64,
        gap: f64,
        sigma: f64,
    ) -> f64;

    /// The force for any input: zero where no bridge could form.
    fn force(&self, pair: &Pair, volume: f64, gap: f64, sigma: f64) -> f64 {
        if !usable(pair, volume, sigma) {
            return 0.0;
        }
        let terms = self.volume_terms(pair, volume);
        self.force_with(pair, &pair.constants(), &terms, volume, gap, sigma)
    }

    /// Whether the law is used inside the range it was derived or fitted for; outside it the
    /// force is still finite (see each law's clamps) and engines warn once per run.
    fn in_fit_range(&self, _pair: &Pair, _volume: f64) -> bool {
        true
    }
}

/// A law's [`CapillaryLaw::volume_terms`]. Rabinovich's and the other closed forms' volume
/// terms cost a product or two and are not kept; Willett's full fit keeps its coefficients, a
/// cubic in ln V* each; a tabulated law keeps the bridge's place on the volume axis, so that a
/// step interpolates along the gap only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VolumeTerms {
    None,
    Willett(WillettTerms),
    Table(TableCell),
}

/// Rabinovich et al. (2005) with the exact immersion depth d; `small_gap` uses the S -> 0 limit
/// of d in the first term (the paper's eq. 15 as printed), the half-filling angle stays exact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rabinovich {
    pub small_gap: bool,
}

/// Willett et al. (2000), the full fitted expression (fitted for theta < 50 deg, V* < 0.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WillettFull;

/// Willett et al. (2000), the simplified expression.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WillettSimple;

/// Weigert and Ripperger (1999), toroidal approximation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WeigertRipperger;

/// Whether a bridge of this pair and volume could form under this surface tension
/// ([`CapillaryLaw::force_with`]).
pub(crate) fn usable(pair: &Pair, volume: f64, sigma: f64) -> bool {
    pair.could_hold(volume) && sigma.is_finite()
}

fn contact_gap(gap: f64) -> f64 {
    if gap > 0.0 {
        gap
    } else {
        0.0
    }
}

impl Rabinovich {
    /// The immersion depth d of the exact cap geometry: `V = 2 pi R_h (d^2 + S d)` for two
    /// spheres, `V = pi r_i (d^2 + 2 S d)` against a plane, in the quotient form that avoids the
    /// cancellation of `-S + sqrt(S^2 + ...)` at large gaps. 0 for volume <= 0.
    pub fn immersion_depth(pair: &Pair, volume: f64, gap: f64) -> f64 {
        Rabinovich::immersion_depth_with(pair, &pair.constants(), volume, gap)
    }

    /// [`Rabinovich::immersion_depth`] with the pair's constants at hand: only multiplications
    /// before the square root, which with the divisions after it makes the force's critical path.
    fn immersion_depth_with(pair: &Pair, c: &PairConstants, volume: f64, gap: f64) -> f64 {
        if volume.is_nan() || volume <= 0.0 {
            return 0.0;
        }
        let s = contact_gap(gap);
        match pair.partner {
            Partner::Sphere { .. } => {
                let a = volume * c.inv_r_h * (0.5 / PI);
                a / (0.5 * s + (0.25 * s * s + a).sqrt())
            }
            Partner::Wall => {
                let a = volume * c.inv_r_h * (1.0 / PI);
                a / (s + (s * s + a).sqrt())
            }
        }
    }
}

/// `phi.sin_cos()` within two ulps, inlined: the half-filling angle of a bridge is below pi/4
/// up to V* of about 0.25, where a Taylor series to x^17 is exact to rounding; past that the
/// library is called. The series is summed by Estrin's scheme (pairs of terms, then pairs of
/// pairs), whose dependency chain is half as long as Horner's: with inlining, consecutive
/// bridges' evaluations overlap.
#[inline]
fn sin_cos_half_filling(phi: f64) -> (f64, f64) {
    // NaN goes to the library too.
    if phi.is_nan() || phi.abs() > std::f64::consts::FRAC_PI_4 {
        return phi.sin_cos();
    }
    let x2 = phi * phi;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    // c[k] multiplies x2^k, k = 0..7: sin x / x - 1 over x2 is sum (-1)^(k+1) x2^k / (2k+3)!,
    // cos x - 1 over x2 is sum (-1)^(k+1) x2^k / (2k+2)!.
    let estrin = |c: [f64; 8]| {
        let p01 = c[0] + c[1] * x2;
        let p23 = c[2] + c[3] * x2;
        let p45 = c[4] + c[5] * x2;
        let p67 = c[6] + c[7] * x2;
        (p01 + p23 * x4) + (p45 + p67 * x4) * x8
    };
    let sin = estrin([
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362880.0,
        -1.0 / 39916800.0,
        1.0 / 6227020800.0,
        -1.0 / 1307674368000.0,
        1.0 / 355687428096000.0,
    ]);
    let cos = estrin([
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40320.0,
        -1.0 / 3628800.0,
        1.0 / 479001600.0,
        -1.0 / 87178291200.0,
        1.0 / 20922789888000.0,
    ]);
    (phi + phi * x2 * sin, 1.0 + x2 * cos)
}

impl CapillaryLaw for Rabinovich {
    #[inline]
    fn force_with(
        &self,
        pair: &Pair,
        c: &PairConstants,
        _: &VolumeTerms,
        volume: f64,
        gap: f64,
        sigma: f64,
    ) -> f64 {
        let s = contact_gap(gap);
        let r = c.r_h;
        let d = Rabinovich::immersion_depth_with(pair, c, volume, s);
        // `1 + S/(2d)` (spheres) and `1 + S/d` (plane) written as d/(d + S/2), d/(d + S).
        let (scale, s_eff) = match pair.partner {
            Partner::Sphere { .. } => (PI * sigma * r * c.cos_sum, 0.5 * s),
            Partner::Wall => (2.0 * PI * sigma * r * c.cos_sum, s),
        };
        let d_first = if self.small_gap {
            Rabinovich::immersion_depth_with(pair, c, volume, 0.0)
        } else {
            d
        };
        let phi = (2.0 * d * c.inv_r_h).sqrt();
        // sin(theta_m + phi) expanded: the angles' part is the bridge's, only phi is this step's.
        let (sin_phi, cos_phi) = sin_cos_half_filling(phi);
        let meniscus = scale * d_first / (d_first + s_eff);
        let tension =
            2.0 * PI * sigma * r * sin_phi * (c.sin_mean * cos_phi + c.cos_mean * sin_phi);
        meniscus + tension
    }
}

/// Below this V* the cubic in ln V* of Willett's fit diverges; V* is evaluated here instead
/// (far outside the fit either way, reported by `in_fit_range`).
const WILLETT_MIN_V_STAR: f64 = 1e-9;
const WILLETT_MAX_THETA: f64 = 50.0 * PI / 180.0;
const WILLETT_MAX_V_STAR: f64 = 0.1;

/// Willett's f1, `ln(F(0) / (2 pi R sigma))`, of the mean angle (rad) and `ln V*`.
fn willett_f1(th: f64, l: f64) -> f64 {
    let th2 = th * th;
    (-0.44507 + 0.050832 * th - 1.1466 * th2)
        + (-0.1119 - 0.000411 * th - 0.1490 * th2) * l
        + (-0.012101 - 0.0036456 * th - 0.01255 * th2) * l * l
        + (-0.0005 - 0.0003505 * th - 0.00029076 * th2) * l * l * l
}

/// Inside the stated fit (theta < 50 deg, V* < 0.1), and where the fit's contact force stays
/// below `2 pi R sigma`, which no bridge exceeds: the cubic in ln V* passes it below V* of
/// about 1e-5 (2.25 times it at V* = 1.4e-8).
fn willett_in_fit_range(pair: &Pair, volume: f64) -> bool {
    let v_star = volume / pair.sphere_equivalent_radius().powi(3);
    let th = pair.theta_mean();
    th <= WILLETT_MAX_THETA
        && v_star <= WILLETT_MAX_V_STAR
        && willett_f1(th, v_star.max(WILLETT_MIN_V_STAR).ln()) <= 0.0
}

/// Willett's dimensionless half gap `S+ = (S/2) sqrt(R/V)`.
fn half_gap_plus(s: f64, r: f64, volume: f64) -> f64 {
    0.5 * s * (r / volume).sqrt()
}

/// What Willett's full fit derives from a bridge's volume ([`VolumeTerms::Willett`]): its four
/// coefficients, `2 pi R` and the factor of S in `S+`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WillettTerms {
    f1: f64,
    f2: f64,
    f3: f64,
    f4: f64,
    two_pi_r: f64,
    /// `sqrt(R/V) / 2`: `S+ = S` times this.
    per_gap: f64,
}

impl WillettTerms {
    /// Clamps (active only outside the fit range): V* below 1e-9 is evaluated at 1e-9.
    fn of(pair: &Pair, volume: f64) -> WillettTerms {
        let r = pair.sphere_equivalent_radius();
        let th = pair.theta_mean();
        let th2 = th * th;
        let l = (volume / r.powi(3)).max(WILLETT_MIN_V_STAR).ln();
        let l2 = l * l;
        let l3 = l2 * l;
        WillettTerms {
            f1: willett_f1(th, l),
            f2: (1.9222 - 0.57473 * th - 1.2918 * th2)
                + (-0.0668 - 0.1201 * th - 0.22574 * th2) * l
                + (-0.0013375 - 0.0068988 * th - 0.01137 * th2) * l2,
            f3: (1.268 - 0.01396 * th - 0.23566 * th2)
                + (0.198 + 0.092 * th - 0.06418 * th2) * l
                + (0.02232 + 0.02238 * th - 0.009853 * th2) * l2
                + (0.0008585 + 0.001318 * th - 0.00053 * th2) * l3,
            f4: (-0.010703 + 0.073776 * th - 0.34742 * th2)
                + (0.03345 + 0.04543 * th - 0.09056 * th2) * l
                + (0.0018574 + 0.004456 * th - 0.006257 * th2) * l2,
            two_pi_r: 2.0 * PI * r,
            per_gap: half_gap_plus(1.0, r, volume),
        }
    }
}

impl CapillaryLaw for WillettFull {
    fn volume_terms(&self, pair: &Pair, volume: f64) -> VolumeTerms {
        VolumeTerms::Willett(WillettTerms::of(pair, volume))
    }

    /// Clamps (active only outside the fit range): those of [`WillettTerms`]; where the fit's
    /// f2 turns negative the force would grow with the gap, so it is capped at its contact
    /// value `2 pi R sigma exp(f1)`; the inner exponent is bounded to stay finite.
    fn force_with(
        &self,
        pair: &Pair,
        _: &PairConstants,
        terms: &VolumeTerms,
        volume: f64,
        gap: f64,
        sigma: f64,
    ) -> f64 {
        let t = match terms {
            VolumeTerms::Willett(t) => *t,
            _ => WillettTerms::of(pair, volume),
        };
        let s = contact_gap(gap);
        let contact = t.two_pi_r * sigma;
        if s == 0.0 {
            return contact * t.f1.exp();
        }
        let ln_s = (s * t.per_gap).ln();
        let inner = (t.f3 * ln_s + t.f4 * ln_s * ln_s).clamp(-700.0, 700.0);
        let exponent = (t.f1 - t.f2 * inner.exp()).min(t.f1);
        contact * exponent.exp()
    }

    fn in_fit_range(&self, pair: &Pair, volume: f64) -> bool {
        willett_in_fit_range(pair, volume)
    }
}

impl CapillaryLaw for WillettSimple {
    fn force_with(
        &self,
        pair: &Pair,
        c: &PairConstants,
        _: &VolumeTerms,
        volume: f64,
        gap: f64,
        sigma: f64,
    ) -> f64 {
        let r = pair.sphere_equivalent_radius();
        let sp = half_gap_plus(contact_gap(gap), r, volume);
        2.0 * PI * r * sigma * c.cos_mean / (1.0 + 2.1 * sp + 10.0 * sp * sp)
    }
}

impl WeigertRipperger {
    /// The half-filling angle beta of Weigert and Ripperger's volume correlation,
    /// `V = 0.12 (2R)^3 (1 + 6 S/(2R)) (1 + 1.1 sin th) sin^4 beta`, capped at 90 deg. The
    /// correlation's gap term grows like sin^4 beta where the exact bridge's grows like
    /// sin^2 beta, so at small filling angles it overestimates beta once the gap is open: this,
    /// not the toroid, is where the law departs from the exact bridge (validation report).
    pub fn filling_angle(pair: &Pair, volume: f64, gap: f64) -> f64 {
        if volume.is_nan() || volume <= 0.0 {
            return 0.0;
        }
        let s = contact_gap(gap);
        let diameter = 2.0 * pair.sphere_equivalent_radius();
        let arg = volume
            / (0.12
                * diameter.powi(3)
                * (1.0 + 6.0 * s / diameter)
                * (1.0 + 1.1 * pair.theta_mean().sin()));
        arg.clamp(0.0, 1.0).powf(0.25).asin()
    }

    /// The toroidal bridge's force at a given half-filling angle `beta` (rad): the law's force
    /// once beta is known, so that the toroid can be judged apart from the volume correlation.
    /// Clamps: where the toroid has no neck (neck radius <= 0, far past any real rupture) the
    /// force is 0; a negative total (the approximation breaking down for beta + theta well
    /// above 90 deg) is clamped to 0.
    pub fn toroid_force(pair: &Pair, beta: f64, gap: f64, sigma: f64) -> f64 {
        let s = contact_gap(gap);
        let r = pair.sphere_equivalent_radius();
        let diameter = 2.0 * r;
        let x = beta + pair.theta_mean();
        let half_sin = (0.5 * beta).sin();
        let h = 2.0 * r * half_sin * half_sin + 0.5 * s;
        // r1 (sin x - 1) = -h cos x/(1 + sin x): finite through cos x = 0.
        let inv_r1 = x.cos() / h;
        let r2 = r * beta.sin() - h * x.cos() / (1.0 + x.sin());
        if r2.is_nan() || r2 <= 0.0 || !inv_r1.is_finite() {
            return 0.0;
        }
        let pressure = sigma * (inv_r1 - 1.0 / r2);
        let sb = beta.sin();
        let f = 0.25 * PI * diameter * diameter * sb * sb * pressure
            + PI * sigma * diameter * sb * x.sin();
        if f.is_finite() {
            f.max(0.0)
        } else {
            0.0
        }
    }
}

impl CapillaryLaw for WeigertRipperger {
    /// The half-filling angle is capped at 90 deg; see [`WeigertRipperger::toroid_force`] for
    /// the toroid's clamps.
    fn force_with(
        &self,
        pair: &Pair,
        _: &PairConstants,
        _: &VolumeTerms,
        volume: f64,
        gap: f64,
        sigma: f64,
    ) -> f64 {
        let beta = WeigertRipperger::filling_angle(pair, volume, gap);
        WeigertRipperger::toroid_force(pair, beta, gap, sigma)
    }
}

/// The capillary laws by name, for scene files, the CLI and tools; the paper's is the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CapillaryModel {
    #[default]
    Rabinovich,
    RabinovichSmallGap,
    Willett,
    WillettSimple,
    Weigert,
    /// The exact static force, from tables that an engine builds for its scene's families
    /// ([`crate::bridge::tables`]).
    YoungLaplace,
}

/// Engines hand their per-scene loop to [`CapillaryModel::dispatch`], which calls `visit` with
/// the concrete law, so the loop is monomorphised and never branches on the model per pair.
pub trait CapillaryVisitor {
    type Out;
    fn visit<C: CapillaryLaw>(self, law: C) -> Self::Out;
}

impl CapillaryModel {
    /// The laws that need no tables.
    pub const CLOSED_FORMS: [CapillaryModel; 5] = [
        CapillaryModel::Rabinovich,
        CapillaryModel::RabinovichSmallGap,
        CapillaryModel::Willett,
        CapillaryModel::WillettSimple,
        CapillaryModel::Weigert,
    ];

    /// The concrete law. `young-laplace` comes without tables here, so every bridge gets its
    /// fallback and is reported outside the fit: engines dispatch it with their tables
    /// ([`crate::liquid::Laws::dispatch`]).
    pub fn dispatch<V: CapillaryVisitor>(self, v: V) -> V::Out {
        match self {
            CapillaryModel::Rabinovich => v.visit(Rabinovich { small_gap: false }),
            CapillaryModel::RabinovichSmallGap => v.visit(Rabinovich { small_gap: true }),
            CapillaryModel::Willett => v.visit(WillettFull),
            CapillaryModel::WillettSimple => v.visit(WillettSimple),
            CapillaryModel::Weigert => v.visit(WeigertRipperger),
            CapillaryModel::YoungLaplace => v.visit(super::tables::YoungLaplace::default()),
        }
    }

    /// Dispatching per call: for tools, not for inner loops.
    pub fn force(&self, pair: &Pair, volume: f64, gap: f64, sigma: f64) -> f64 {
        struct Eval<'a>(&'a Pair, f64, f64, f64);
        impl CapillaryVisitor for Eval<'_> {
            type Out = f64;
            fn visit<C: CapillaryLaw>(self, law: C) -> f64 {
                law.force(self.0, self.1, self.2, self.3)
            }
        }
        self.dispatch(Eval(pair, volume, gap, sigma))
    }

    pub fn in_fit_range(&self, pair: &Pair, volume: f64) -> bool {
        struct Check<'a>(&'a Pair, f64);
        impl CapillaryVisitor for Check<'_> {
            type Out = bool;
            fn visit<C: CapillaryLaw>(self, law: C) -> bool {
                law.in_fit_range(self.0, self.1)
            }
        }
        self.dispatch(Check(pair, volume))
    }
}

// The closed forms, then the tabulated exact one.
super::named!(
    CapillaryModel,
    "capillary law",
    [
        ("rabinovich", CapillaryModel::Rabinovich),
        ("rabinovich-small-gap", CapillaryModel::RabinovichSmallGap),
        ("willett", CapillaryModel::Willett),
        ("willett-simple", CapillaryModel::WillettSimple),
        ("weigert", CapillaryModel::Weigert),
        ("young-laplace", CapillaryModel::YoungLaplace),
    ]
);

#[cfg(test)]
mod tests {
    use super::sin_cos_half_filling;

    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    #[test]
    fn the_inlined_sine_and_cosine_of_the_half_filling_angle_agree_with_the_library() {
        let n = 200_000;
        for k in 0..=n {
            let phi = std::f64::consts::FRAC_PI_4 * (2.0 * k as f64 / n as f64 - 1.0);
            let (s, c) = sin_cos_half_filling(phi);
            let (s_ref, c_ref) = phi.sin_cos();
            assert!(ulps(s, s_ref) <= 2.0, "sin({phi}) = {s}, library {s_ref}");
            assert!(ulps(c, c_ref) <= 2.0, "cos({phi}) = {c}, library {c_ref}");
        }
        for phi in [0.8, 1.2, std::f64::consts::FRAC_PI_2, 3.0, f64::NAN] {
            let (s, c) = sin_cos_half_filling(phi);
            let (s_ref, c_ref) = phi.sin_cos();
            assert!(s.to_bits() == s_ref.to_bits() && c.to_bits() == c_ref.to_bits());
        }
    }
}
