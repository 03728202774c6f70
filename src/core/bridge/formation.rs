//! When a bridge forms and how much liquid each partner gives it (validation/models.md section 1).
//! `l_*` is the total liquid a particle holds, `wall_film` the wall's film thickness W_lf.
//! Negative holdings count as none.

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FormationCriterion {
    /// The liquid films touch: `S <= h_i + h_j`.
    #[default]
    Film,
    /// The solids touch: `S <= 0` (LIGGGHTS, YADE, MercuryDPM).
    Contact,
}

super::named!(
    FormationCriterion,
    "formation criterion",
    [
        ("film", FormationCriterion::Film),
        ("contact", FormationCriterion::Contact),
    ]
);

impl FormationCriterion {
    /// Whether partners at `gap` with film thicknesses `h_i`, `h_j` are close enough to bridge
    /// (the caller also checks the gap is below the rupture gap of the volume it would get).
    pub fn reached(&self, gap: f64, h_i: f64, h_j: f64) -> bool {
        match self {
            FormationCriterion::Film => gap <= h_i.max(0.0) + h_j.max(0.0),
            FormationCriterion::Contact => gap <= 0.0,
        }
    }
}

/// Shi and McCarthy: each sphere gives the liquid on its cap facing the other one.
/// Returns (given by i, given by j).
pub fn sphere_sphere_volumes(r_i: f64, l_i: f64, r_j: f64, l_j: f64) -> (f64, f64) {
    let sum = r_i + r_j;
    let cap = |r_other: f64| {
        let c = r_other / sum;
        // 1 - sqrt(1 - c^2) without cancellation for small c.
        c * c / (1.0 + (1.0 - c * c).max(0.0).sqrt())
    };
    (0.5 * l_i.max(0.0) * cap(r_j), 0.5 * l_j.max(0.0) * cap(r_i))
}

/// A wall element larger than the particle (half-side > r_i). Returns (particle, wall).
pub fn large_wall_volumes(r_i: f64, l_i: f64, wall_film: f64) -> (f64, f64) {
    let cap = 1.0 - 0.75f64.sqrt();
    (
        0.5 * l_i.max(0.0) * cap,
        wall_film.max(0.0) * std::f64::consts::PI * r_i * r_i / 4.0,
    )
}

/// A wall element smaller than the particle, e.g. a screen wire of radius `r_w`: the particle
/// gives the sixth of its zone `4 pi r_i r_w` that touches the wire. Returns (particle, wall).
pub fn small_wall_volumes(r_i: f64, l_i: f64, r_w: f64, wall_film: f64) -> (f64, f64) {
    (
        l_i.max(0.0) * r_w / (6.0 * r_i),
        2.0 * wall_film.max(0.0) * r_i * r_w,
    )
}
