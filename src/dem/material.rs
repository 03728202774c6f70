//! Materials, particle types and the per type-pair contact coefficients.
//!
//! The scene states, per material pair, a Coulomb friction, a rolling-resistance arm \[m\] and a
//! coefficient of restitution (the paper's Table 3). LIGGGHTS's `hooke/stiffness` takes none of
//! them directly; the translation, used identically by the native engine and by wetdem's
//! LIGGGHTS inputs, is:
//! - one atom type per particle class (material and diameter), so every type has one mass and
//!   one radius;
//! - `absolute_damping on` with `gamman_abs = sqrt(4 meff kn ln^2 e / (ln^2 e + pi^2))`, meff the
//!   reduced mass of the two types (particle-wall: the particle's mass): each pair of classes
//!   rebounds with exactly the stated e;
//! - `gammat_abs = gamman_abs` when tangential damping is on (what LIGGGHTS's `hooke` does);
//! - `coefficientRollingFriction = arm / R_eff` with R_eff = r_i r_j / (r_i + r_j) (wall: r_i),
//!   so the rolling torque arm is the stated length.

use super::contact::{damping_for_restitution, PairParams, RollingModel};

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Contact angle with the liquid \[rad\].
    pub contact_angle: f64,
}

/// What a scene states for one pair of materials.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interaction {
    pub friction: f64,
    /// Rolling-resistance arm \[m\].
    pub rolling_arm: f64,
    pub restitution: f64,
}

/// One particle class: every particle of a type has the same material, radius and mass.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleType {
    pub name: String,
    pub material: usize,
    pub radius: f64,
    pub mass: f64,
}

/// Scene-wide contact settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSettings {
    pub kn: f64,
    pub kt: f64,
    pub tangential_damping: bool,
    pub rolling: RollingModel,
}

/// Coefficients for every particle-type pair and particle-type/wall-material pair.
#[derive(Clone, Debug)]
pub struct ContactTable {
    types: usize,
    materials: usize,
    pair: Vec<PairParams>,
    /// Per particle type and material; `None` where no wall of that material can exist.
    wall: Vec<Option<PairParams>>,
    pub rolling: RollingModel,
}

impl ContactTable {
    /// `interaction(a, b)` gives the stated coefficients of materials a and b (symmetric); every
    /// pair of particle materials must have them, particle-wall pairs for `wall_materials`.
    pub fn build<F>(
        types: &[ParticleType],
        materials: usize,
        wall_materials: &[usize],
        settings: &ContactSettings,
        interaction: F,
    ) -> Self
    where
        F: Fn(usize, usize) -> Interaction,
    {
        let params = |mi: usize, mj: usize, meff: f64, reff: f64| {
            let it = interaction(mi, mj);
            let gamma_n = damping_for_restitution(it.restitution, settings.kn, meff);
            PairParams {
                kn: settings.kn,
                kt: settings.kt,
                gamma_n,
                gamma_t: if settings.tangential_damping {
                    gamma_n
                } else {
                    0.0
                },
                friction: it.friction,
                rolling: it.rolling_arm / reff,
            }
        };
        let mut pair = Vec::with_capacity(types.len() * types.len());
        for a in types {
            for b in types {
                let meff = a.mass * b.mass / (a.mass + b.mass);
                let reff = a.radius * b.radius / (a.radius + b.radius);
                pair.push(params(a.material, b.material, meff, reff));
            }
        }
        let mut wall = Vec::with_capacity(types.len() * materials);
        for a in types {
            for m in 0..materials {
                wall.push(
                    wall_materials
                        .contains(&m)
                        .then(|| params(a.material, m, a.mass, a.radius)),
                );
            }
        }
        ContactTable {
            types: types.len(),
            materials,
            pair,
            wall,
            rolling: settings.rolling,
        }
    }

    #[inline]
    pub fn pair(&self, ti: usize, tj: usize) -> &PairParams {
        &self.pair[ti * self.types + tj]
    }

    #[inline]
    pub fn wall(&self, ti: usize, material: usize) -> &PairParams {
        self.wall[ti * self.materials + material]
            .as_ref()
            .expect("walls are made only of the table's wall materials")
    }
}
