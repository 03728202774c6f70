//! The contact laws of LIGGGHTS 3.8, transcribed from its headers so that both engines agree to
//! rounding: `hooke/stiffness` normal force (`normal_model_hooke_stiffness.h`, with
//! `absolute_damping on`), `tangential history` (`tangential_model_history.h`), rolling friction
//! `cdt` and `epsd2` (`rolling_model_cdt.h`, `rolling_model_epsd2.h`), and the relative
//! kinematics of `surface_model_default.h`.
//!
//! Sign conventions are LIGGGHTS's: `en` points from the partner to particle i, `vn < 0` on
//! approach, the overlap `deltan > 0` in contact. Every function is written so that evaluating a
//! pair from j's side gives the exact negation of i's side (bit for bit), and one evaluation
//! also gives j's torque exactly as j's own evaluation would: the engine evaluates each pair
//! once, and the result does not depend on which side it took.

use super::Vec3;

/// Rolling resistance model (`rolling_friction` in LIGGGHTS).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RollingModel {
    Off,
    /// Constant directional torque: |M| = mu_r * k_n * deltan * R_eff along the relative spin.
    Cdt,
    /// Elastic-plastic spring: torque spring k_t R_eff^2 limited by mu_r |F_n| R_eff.
    Epsd2,
}

/// Coefficients of one type pair (particle type with particle type or wall material).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairParams {
    /// Normal stiffness [N/m].
    pub kn: f64,
    /// Tangential stiffness [N/m].
    pub kt: f64,
    /// Normal damping [N s/m] (`gamman_abs`).
    pub gamma_n: f64,
    /// Tangential damping [N s/m] (`gammat_abs`); 0 when tangential damping is off.
    pub gamma_t: f64,
    /// Coulomb friction coefficient (`coefficientFriction`).
    pub friction: f64,
    /// Dimensionless rolling friction (`coefficientRollingFriction`; arm = coefficient x R_eff).
    pub rolling: f64,
}

/// The normal damping [N s/m] that gives a linear spring-dashpot of stiffness `kn` between
/// masses of effective mass `meff` the coefficient of restitution `e` (contact ending at zero
/// overlap). This is LIGGGHTS's own `hooke` formula, sqrt(4 meff kn ln^2 e / (ln^2 e + pi^2)).
pub fn damping_for_restitution(e: f64, kn: f64, meff: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let log_e = e.ln();
    let sq = log_e * log_e;
    (4.0 * meff * kn * sq / (sq + std::f64::consts::PI * std::f64::consts::PI)).sqrt()
}

/// Duration of a linear spring-dashpot contact \[s\]: pi / damped angular frequency.
pub fn contact_time(kn: f64, gamma_n: f64, meff: f64) -> f64 {
    let w0_sq = kn / meff;
    let decay = gamma_n / (2.0 * meff);
    std::f64::consts::PI / (w0_sq - decay * decay).max(f64::MIN_POSITIVE).sqrt()
}

/// Per-contact state kept between steps (LIGGGHTS's contact history).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct History {
    /// Accumulated tangential displacement.
    pub shear: Vec3,
    /// Rolling spring torque (EPSD2 only).
    pub roll_torque: Vec3,
}

/// Where and how a particle touches its partner at the start of the force evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Touch {
    /// x_i minus the partner's point: the partner's centre, or the contact point on a wall.
    pub delta: Vec3,
    /// |delta|.
    pub r: f64,
    /// Overlap r_i + r_j - r (sphere pair) or r_i - r (wall).
    pub deltan: f64,
    pub radius_i: f64,
    /// Partner's radius; `None` for a wall.
    pub radius_j: Option<f64>,
    pub v_i: Vec3,
    /// Partner's velocity: its centre's, or the wall's at the contact point.
    pub v_j: Vec3,
    pub omega_i: Vec3,
    /// Partner's angular velocity (zero for walls, which LIGGGHTS ignores there).
    pub omega_j: Vec3,
}

/// Force and torque on particle i, and the torque on its partner particle (the partner's force
/// is `-force`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reaction {
    pub force: Vec3,
    pub torque: Vec3,
    /// Zero against a wall.
    pub torque_partner: Vec3,
    /// Normal force magnitude (elastic plus damping), for diagnostics.
    pub fn_total: f64,
}

/// One contact evaluation; advances `history` by `dt`.
#[inline]
pub fn evaluate(
    t: &Touch,
    p: &PairParams,
    rolling: RollingModel,
    history: &mut History,
    dt: f64,
) -> Reaction {
    let rinv = 1.0 / t.r;
    let en = t.delta * rinv;
    let vr = t.v_i - t.v_j;
    let vn = vr.dot(&en);
    let vt = vr - en * vn;
    let deltan = t.deltan;
    let cri = t.radius_i - 0.5 * deltan;
    let (crj, wr) = match t.radius_j {
        None => (0.0, t.omega_i * (cri * rinv)),
        Some(rj) => {
            let crj = rj - 0.5 * deltan;
            (crj, (t.omega_i * cri + t.omega_j * crj) * rinv)
        }
    };
    // vtr = vt - (wr x delta) in LIGGGHTS's component form, i.e. vt + delta x wr.
    let vtr = vt + t.delta.cross(&wr);

    let fn_total = p.kn * deltan - p.gamma_n * vn;

    let shear = &mut history.shear;
    *shear += vtr * dt;
    let rsht = shear.dot(&en);
    *shear -= en * rsht;
    let shrmag = shear.norm();
    let mut ft = -*shear * p.kt;
    let ft_shear = p.kt * shrmag;
    let ft_friction = p.friction * fn_total.abs();
    if ft_shear > ft_friction {
        if shrmag != 0.0 {
            ft *= ft_friction / ft_shear;
            *shear = -ft / p.kt;
        } else {
            ft = Vec3::zeros();
        }
    } else {
        ft -= vtr * p.gamma_t;
    }
    let reff = match t.radius_j {
        None => t.radius_i,
        Some(rj) => t.radius_i * rj / (t.radius_i + rj),
    };
    // The relative spin that rolling resists: LIGGGHTS uses omega_i - omega_j between
    // particles and the contact-point spin wr against walls.
    let spin = match t.radius_j {
        None => wr,
        Some(_) => t.omega_i - t.omega_j,
    };
    let rolling_torque = match rolling {
        RollingModel::Off => Vec3::zeros(),
        RollingModel::Cdt => {
            let mag = spin.norm();
            if mag > 0.0 {
                let r_torque = spin * (p.rolling * p.kn * deltan * reff / mag);
                r_torque - en * r_torque.dot(&en)
            } else {
                Vec3::zeros()
            }
        }
        RollingModel::Epsd2 => {
            let spin_t = spin - en * spin.dot(&en);
            let kr = p.kt * reff * reff;
            let mut r_torque = history.roll_torque + spin_t * (dt * kr);
            let mag = r_torque.norm();
            let max = fn_total.abs() * reff * p.rolling;
            if mag > max {
                r_torque *= max / mag;
            }
            history.roll_torque = r_torque;
            r_torque
        }
    };
    // j's own evaluation has en and ft both negated, hence the same en x ft, and the negated
    // rolling torque.
    let tor = en.cross(&ft);
    let torque_partner = match t.radius_j {
        None => Vec3::zeros(),
        Some(_) => -tor * crj + rolling_torque,
    };
    Reaction {
        force: en * fn_total + ft,
        torque: -tor * cri - rolling_torque,
        torque_partner,
        fn_total,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> PairParams {
        PairParams {
            kn: 1e5,
            kt: 2e4,
            gamma_n: 0.3,
            gamma_t: 0.3,
            friction: 0.35,
            rolling: 0.02,
        }
    }

    fn touch(sign: f64) -> Touch {
        Touch {
            delta: Vec3::new(0.0049, 0.0003, -0.0002) * sign,
            r: Vec3::new(0.0049, 0.0003, -0.0002).norm(),
            deltan: 0.005 - Vec3::new(0.0049, 0.0003, -0.0002).norm(),
            radius_i: if sign > 0.0 { 0.002 } else { 0.003 },
            radius_j: Some(if sign > 0.0 { 0.003 } else { 0.002 }),
            v_i: Vec3::new(0.1, -0.2, 0.05) * sign,
            v_j: Vec3::new(-0.1, 0.2, -0.05) * sign,
            omega_i: if sign > 0.0 {
                Vec3::new(3.0, 1.0, -2.0)
            } else {
                Vec3::new(-1.0, 4.0, 0.5)
            },
            omega_j: if sign > 0.0 {
                Vec3::new(-1.0, 4.0, 0.5)
            } else {
                Vec3::new(3.0, 1.0, -2.0)
            },
        }
    }

    #[test]
    fn both_sides_of_a_pair_are_exact_negations() {
        for rolling in [RollingModel::Off, RollingModel::Cdt, RollingModel::Epsd2] {
            let (mut hi, mut hj) = (History::default(), History::default());
            for _ in 0..50 {
                let a = evaluate(&touch(1.0), &params(), rolling, &mut hi, 1e-5);
                let b = evaluate(&touch(-1.0), &params(), rolling, &mut hj, 1e-5);
                assert_eq!(a.force, -b.force);
                assert_eq!(a.torque_partner, b.torque);
                assert_eq!(b.torque_partner, a.torque);
                assert_eq!(hi.shear, -hj.shear);
                assert_eq!(a.fn_total, b.fn_total);
            }
        }
    }

    #[test]
    fn damping_reproduces_the_analytic_restitution() {
        // Exact solution of m x'' + g x' + k x = 0 from x = 0, x' = v0 until x returns to 0.
        let (kn, meff, e) = (1e5, 4e-5, 0.8);
        let g = damping_for_restitution(e, kn, meff);
        let tc = contact_time(kn, g, meff);
        let decay = g / (2.0 * meff);
        assert!((((-decay) * tc).exp() - e).abs() < 1e-12);
        assert_eq!(damping_for_restitution(1.0, kn, meff), 0.0);
    }
}
