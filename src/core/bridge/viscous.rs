//! Viscous forces of a liquid bridge (validation/models.md section 3). The gap is replaced by
//! `S + S_min`, `S_min = s_min_factor R*`, so the lubrication singularity at contact stays
//! finite; overlaps (gap < 0) are evaluated at gap 0.

use super::{Pair, PairConstants, Partner, Vec3};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalViscous {
    Off,
    /// Pitois et al. (2000): Reynolds lubrication reduced by the finite bridge volume.
    #[default]
    Pitois,
    /// Adams and Perchard (1985): Reynolds lubrication (Pitois with X = 1).
    AdamsPerchard,
}

super::named!(
    NormalViscous,
    "normal viscous law",
    [
        ("off", NormalViscous::Off),
        ("pitois", NormalViscous::Pitois),
        ("adams-perchard", NormalViscous::AdamsPerchard),
    ]
);

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TangentialViscous {
    Off,
    /// Goldman, Cox and Brenner (1967), with the near and far gap regimes.
    #[default]
    Goldman,
    /// The paper's eq. 27: one coefficient for sliding and rolling together.
    Simple,
}

super::named!(
    TangentialViscous,
    "tangential viscous law",
    [
        ("off", TangentialViscous::Off),
        ("goldman", TangentialViscous::Goldman),
        ("simple", TangentialViscous::Simple),
    ]
);

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viscous {
    /// Dynamic viscosity in Pa s.
    pub eta: f64,
    pub normal: NormalViscous,
    pub tangential: TangentialViscous,
    /// S_min / R*; validation/models.md default 0.001.
    pub s_min_factor: f64,
}

/// Relative motion at the bridge. `v` is the velocity of i's centre minus j's (for a wall, the
/// wall's velocity at the contact point); rotation enters only through `w_s`, so `v` must not
/// include it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relative {
    /// Unit vector from i to j.
    pub n: Vec3,
    pub v: Vec3,
    /// `r_i w_i + r_j w_j` (a wall: `r_i w_i`).
    pub w_s: Vec3,
}

/// Force on i (j gets `-force_i`) and the torques on both; `torque_j` is zero for a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscousForce {
    pub force_i: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
}

impl ViscousForce {
    pub const ZERO: ViscousForce = ViscousForce {
        force_i: Vec3::new(0.0, 0.0, 0.0),
        torque_i: Vec3::new(0.0, 0.0, 0.0),
        torque_j: Vec3::new(0.0, 0.0, 0.0),
    };
}

impl Default for Viscous {
    fn default() -> Self {
        Viscous {
            eta: 0.0,
            normal: NormalViscous::default(),
            tangential: TangentialViscous::default(),
            s_min_factor: 0.001,
        }
    }
}

/// The most of its approach speed a particle may lose to lubrication in one time step
/// ([`Viscous::damping_per_step`]): at 1 the force stops the approach within the step; beyond it,
/// the engines' explicit step no longer follows the law.
pub const DAMPING_PER_STEP_LIMIT: f64 = 1.0;

/// A particle whose lubrication the time step does not resolve ([`Viscous::unresolved_damping`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnresolvedDamping {
    /// [`Viscous::damping_per_step`] of the particle.
    pub q: f64,
    /// Each of these alone brings `q` to [`DAMPING_PER_STEP_LIMIT`]: the time step, the viscosity
    /// and the `s_min_factor`.
    pub largest_dt: f64,
    pub largest_eta: f64,
    pub smallest_s_min_factor: f64,
}

/// Goldman's sliding coefficient `8/15 ln(R*/S) + 0.9588` from `ln(R*/S)`, clamped at zero
/// where it would turn negative (S > 6 R*).
fn sliding_coefficient(ln_r_over_s: f64) -> f64 {
    (8.0 / 15.0 * ln_r_over_s + 0.9588).max(0.0)
}

impl Viscous {
    /// Whether any viscous term is active; engines skip the call entirely otherwise.
    pub fn is_active(&self) -> bool {
        self.eta > 0.0
            && (self.normal != NormalViscous::Off || self.tangential != TangentialViscous::Off)
    }

    /// `S_min` for a pair of this R*.
    pub fn s_min(&self, r_star: f64) -> f64 {
        self.s_min_factor.max(0.0) * r_star
    }

    /// The largest share of a particle's approach speed the normal lubrication term takes in
    /// one time step of an explicit integrator: `q = c dt / m`, with the damping coefficient
    /// `c = 6 pi eta R*^2 / S_min` of a sphere at the closest gap to a plane (Adams and Perchard;
    /// Pitois's is below it). No partner damps more: for two spheres `q` is a weighted mean of
    /// their own, and a wire's smaller R* damps less. Velocity Verlet multiplies the approach
    /// speed by `1 - q` every step, so past [`DAMPING_PER_STEP_LIMIT`] the force reverses the
    /// motion within a step, and past 2 the motion grows without bound.
    pub fn damping_per_step(&self, radius: f64, mass: f64, dt: f64) -> f64 {
        if !self.is_active() || self.normal == NormalViscous::Off {
            return 0.0;
        }
        6.0 * PI * self.eta * radius / self.s_min_factor * dt / mass
    }

    /// The particle's damping when the step cannot follow the law for it (past
    /// [`DAMPING_PER_STEP_LIMIT`], or not a number), with what would: what both engines refuse
    /// to run, and the remedies their messages offer.
    pub fn unresolved_damping(&self, radius: f64, mass: f64, dt: f64) -> Option<UnresolvedDamping> {
        let q = self.damping_per_step(radius, mass, dt);
        (q.is_nan() || q > DAMPING_PER_STEP_LIMIT).then(|| UnresolvedDamping {
            q,
            largest_dt: dt * DAMPING_PER_STEP_LIMIT / q,
            largest_eta: self.eta * DAMPING_PER_STEP_LIMIT / q,
            smallest_s_min_factor: self.s_min_factor * q / DAMPING_PER_STEP_LIMIT,
        })
    }

    /// The forces for any input: zero where no bridge could form or no term is active.
    pub fn force(&self, pair: &Pair, volume: f64, gap: f64, rel: &Relative) -> ViscousForce {
        if !(self.is_active() && pair.could_hold(volume)) {
            return ViscousForce::ZERO;
        }
        self.force_with(pair, &pair.constants(), volume, gap, rel)
    }

    /// [`Viscous::force`] with the pair's constants at hand (engines keep them per bridge), for
    /// a bridge that could form (as [`CapillaryLaw::force_with`](super::CapillaryLaw::force_with))
    /// and laws that are active: one division by the gap, the rest products.
    #[inline]
    pub fn force_with(
        &self,
        pair: &Pair,
        c: &PairConstants,
        volume: f64,
        gap: f64,
        rel: &Relative,
    ) -> ViscousForce {
        let r_star = c.r_star;
        let s = gap.max(0.0) + self.s_min(r_star);
        if s.is_nan() || s <= 0.0 {
            return ViscousForce::ZERO;
        }
        let inv_s = 1.0 / s;
        let n = rel.n;
        let v_n = rel.v.dot(&n) * n;
        let normal = match self.normal {
            NormalViscous::Off => Vec3::zeros(),
            NormalViscous::Pitois => {
                let x = 1.0 - 1.0 / (1.0 + volume * c.inv_r_star * inv_s * inv_s / PI).sqrt();
                -6.0 * PI * self.eta * r_star * r_star * inv_s * x * x * v_n
            }
            NormalViscous::AdamsPerchard => -6.0 * PI * self.eta * r_star * r_star * inv_s * v_n,
        };
        let v_t = rel.v - v_n;
        let roll = rel.w_s.cross(&n);
        let scale = 6.0 * PI * self.eta * r_star;
        let tangential = match self.tangential {
            TangentialViscous::Off => Vec3::zeros(),
            TangentialViscous::Goldman => {
                let ln_r_over_s = (r_star * inv_s).ln();
                let slide = -scale * sliding_coefficient(ln_r_over_s) * v_t;
                let rolling = if s < 0.1 * r_star {
                    scale * (2.0 / 15.0 * ln_r_over_s - 0.2526).max(0.0)
                } else {
                    let q = r_star / (s + r_star);
                    scale / 8.0 * q.powi(4) * (1.0 - 3.0 / 8.0 * q)
                };
                slide - rolling * roll
            }
            TangentialViscous::Simple => {
                -scale * sliding_coefficient((r_star * inv_s).ln()) * (v_t + roll)
            }
        };
        let r_j = match pair.partner {
            Partner::Sphere { radius } => radius,
            Partner::Wall => 0.0,
        };
        ViscousForce {
            force_i: normal + tangential,
            torque_i: (pair.r_i * n).cross(&tangential),
            torque_j: (r_j * n).cross(&tangential),
        }
    }
}
