//! Rupture distance of a bridge (validation/models.md section 4). A bridge ruptures in the first step with
//! `S > S_rup`.

use super::tables::YoungLaplace;
use super::{Pair, Partner};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RuptureCriterion {
    /// Lian et al. (1993): `(1 + theta/2) V^(1/3)`.
    Lian,
    /// Willett et al. (2000), equal spheres.
    Willett,
    /// Willett et al. (2000), unequal spheres (the paper's eq. 32, larger radius r_a).
    WillettUnequal,
    /// `Willett` for equal radii, `WillettUnequal` otherwise (a wall counts as unequal).
    #[default]
    Auto,
    /// The fold of the Young-Laplace solution: the tables of the capillary law
    /// `young-laplace` ([`Rupture::gap_in`]). A bridge they do not cover (another family, a
    /// volume beyond a table) ruptures as `Auto` says.
    YoungLaplace,
}

super::named!(
    RuptureCriterion,
    "rupture criterion",
    [
        ("lian", RuptureCriterion::Lian),
        ("willett", RuptureCriterion::Willett),
        ("willett-unequal", RuptureCriterion::WillettUnequal),
        ("auto", RuptureCriterion::Auto),
        ("young-laplace", RuptureCriterion::YoungLaplace),
    ]
);

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rupture {
    pub criterion: RuptureCriterion,
    /// Pitois' dynamic lengthening `S_rup (1 + sqrt(Ca))`.
    pub dynamic: bool,
}

/// `Ca = eta |v_i - v_j| / sigma`, for [`Rupture::gap`]; 0 when sigma is not positive.
pub fn capillary_number(eta: f64, relative_speed: f64, sigma: f64) -> f64 {
    if sigma > 0.0 {
        (eta * relative_speed.abs() / sigma).max(0.0)
    } else {
        0.0
    }
}

impl Rupture {
    /// The rupture gap in metres. Walls are the limit of an infinitely large sphere
    /// (`R_h -> 2 r_i`, `r_b/r_a -> 0`). A volume `<= 0` or an invalid pair gives 0 (the
    /// bridge cannot hold); a negative or non-finite capillary number counts as 0. Without
    /// tables, `YoungLaplace` is `Auto` ([`Rupture::gap_in`] has them).
    pub fn gap(&self, pair: &Pair, volume: f64, capillary_number: f64) -> f64 {
        self.gap_of(None, pair, volume, capillary_number)
    }

    /// [`Rupture::gap`] with the tables that `YoungLaplace` reads its static gap from.
    pub fn gap_in(
        &self,
        tables: &YoungLaplace,
        pair: &Pair,
        volume: f64,
        capillary_number: f64,
    ) -> f64 {
        self.gap_of(Some(tables), pair, volume, capillary_number)
    }

    /// Without tables (an empty `YoungLaplace` holds two allocations: not for a call).
    fn gap_of(
        &self,
        tables: Option<&YoungLaplace>,
        pair: &Pair,
        volume: f64,
        capillary_number: f64,
    ) -> f64 {
        if !(volume.is_finite() && volume > 0.0 && pair.is_valid()) {
            return 0.0;
        }
        let exact = match self.criterion {
            RuptureCriterion::YoungLaplace => tables.and_then(|t| t.rupture_gap(pair, volume)),
            _ => None,
        };
        let s_rup = exact.unwrap_or_else(|| closed_form(self.criterion, pair, volume));
        if self.dynamic && capillary_number > 0.0 && capillary_number.is_finite() {
            s_rup * (1.0 + capillary_number.sqrt())
        } else {
            s_rup
        }
    }

    /// Whether [`Rupture::gap_in`] gives this bridge the criterion's own gap (false when
    /// `YoungLaplace` falls back for want of a table).
    pub fn covers(&self, tables: &YoungLaplace, pair: &Pair, volume: f64) -> bool {
        self.criterion != RuptureCriterion::YoungLaplace
            || tables.rupture_gap(pair, volume).is_some()
    }
}

/// The static gap of a closed-form criterion (`YoungLaplace` as `Auto`), for a valid pair and
/// a positive volume.
fn closed_form(criterion: RuptureCriterion, pair: &Pair, volume: f64) -> f64 {
    let r = pair.sphere_equivalent_radius();
    let v_star = volume / r.powi(3);
    let c1 = v_star.cbrt();
    let ratio = match pair.partner {
        Partner::Sphere { radius } => {
            let (a, b) = if pair.r_i >= radius {
                (pair.r_i, radius)
            } else {
                (radius, pair.r_i)
            };
            b / a
        }
        Partner::Wall => 0.0,
    };
    let equal = ratio == 1.0;
    let willett = |pair: &Pair| r * (1.0 + 0.5 * pair.theta_mean()) * (c1 + 0.1 * c1 * c1);
    let unequal = |pair: &Pair| {
        r * (1.0 + (pair.theta_i + pair.theta_j) / 8.0 * (1.0 + ratio))
            * (c1 + (0.5 * ratio - 0.4) * c1 * c1)
    };
    let s_rup = match criterion {
        RuptureCriterion::Lian => (1.0 + 0.5 * pair.theta_mean()) * volume.cbrt(),
        RuptureCriterion::Willett => willett(pair),
        RuptureCriterion::WillettUnequal => unequal(pair),
        RuptureCriterion::Auto | RuptureCriterion::YoungLaplace if equal => willett(pair),
        RuptureCriterion::Auto | RuptureCriterion::YoungLaplace => unequal(pair),
    };
    s_rup.max(0.0)
}
