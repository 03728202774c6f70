//! One liquid bridge: capillary, viscous, rupture, formation volume, film, transfer ratio and
//! the exact Young-Laplace solver. Pure functions on plain numbers; no DEM state.
//!
//! Conventions (validation/models.md section 0): SI units, angles in radians, `gap` is the
//! surface-to-surface distance S (negative when the bodies overlap), forces are attractive when
//! positive, `n` points from i to j.
//!
//! Radii: [`Pair::r_h`] (`2 r_i r_j/(r_i + r_j)`, `r_i` for a wall) is what the capillary laws,
//! V* and S+ use; [`Pair::r_star`] (`r_i r_j/(r_i + r_j)`, `r_i` for a wall) is what the viscous
//! laws use. The laws published for two spheres only (Willett, Weigert-Ripperger) treat a wall as
//! a sphere of infinite radius, whose limit is [`Pair::sphere_equivalent_radius`] = `2 r_i`; that
//! keeps every law at the same contact force `4 pi sigma r_i cos(theta)` against a plane.
//!
//! Out-of-range inputs never panic and never give NaN: a volume `<= 0` gives no force and a zero
//! rupture gap, a gap `<= 0` is evaluated at contact, zero, negative or non-finite radii are the caller's
//! bug but give zero forces and a zero rupture gap ([`Pair::is_valid`]). Each law documents
//! its own clamps.

/// A model name that is none of the known ones; its message lists those.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {kind} `{name}` (expected {expected})")]
pub struct UnknownName {
    pub kind: &'static str,
    pub name: String,
    pub expected: String,
}

/// A law chosen by name. Scenes (through serde), the LIGGGHTS fix's keywords and the command
/// line all read and write a law through its [`Named::NAMES`], so each law has one spelling.
pub trait Named: Copy + PartialEq + Sized + 'static {
    /// What the names name, for messages ("rupture criterion").
    const KIND: &'static str;
    /// Every law of the kind with its name.
    const NAMES: &'static [(&'static str, Self)];

    /// Every law of the kind, in the order of [`Named::NAMES`].
    fn all() -> impl Iterator<Item = Self> {
        Self::NAMES.iter().map(|&(_, v)| v)
    }

    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, v)| *v == self)
            .map(|(n, _)| *n)
            .expect("every law of a kind is in its NAMES")
    }

    /// The law spelled `name`.
    fn from_name(name: &str) -> Result<Self, UnknownName> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, v)| v)
            .ok_or_else(|| UnknownName {
                kind: Self::KIND,
                name: name.to_string(),
                expected: Self::NAMES
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

/// [`Named`] for a law enum, with `FromStr`, `Display` and serde as its name.
macro_rules! named {
    ($t:ty, $kind:literal, [$(($name:literal, $law:expr)),+ $(,)?]) => {
        impl $crate::bridge::Named for $t {
            const KIND: &'static str = $kind;
            const NAMES: &'static [(&'static str, $t)] = &[$(($name, $law)),+];
        }
        impl std::str::FromStr for $t {
            type Err = $crate::bridge::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$t as $crate::bridge::Named>::from_name(s)
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::bridge::Named::name(*self))
            }
        }
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str($crate::bridge::Named::name(*self))
            }
        }
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let name = <String as serde::Deserialize>::deserialize(d)?;
                <$t as $crate::bridge::Named>::from_name(&name).map_err(serde::de::Error::custom)
            }
        }
    };
}
pub(crate) use named;

pub mod capillary;
pub mod curve;
pub mod film;
pub mod formation;
mod numeric;
pub mod rupture;
pub mod tables;
pub mod transfer;
pub mod viscous;
pub mod young_laplace;

/// A contact angle in degrees as radians, if the bridge laws hold for it: every capillary law
/// here is a fit or a solution for wetting liquids, 0 <= theta < 90 degrees (at 90 and above the
/// meniscus turns and the "bridge" pushes); the one check of scenes and the fix's keywords.
pub fn contact_angle(degrees: f64) -> Result<f64, String> {
    if (0.0..90.0).contains(&degrees) {
        Ok(degrees.to_radians())
    } else {
        Err(format!(
            "a contact angle of the bridge laws lies in 0 <= angle < 90 degrees (a wetting liquid), got {degrees}"
        ))
    }
}

pub use capillary::{
    CapillaryLaw, CapillaryModel, CapillaryVisitor, Rabinovich, VolumeTerms, WeigertRipperger,
    WillettFull, WillettSimple,
};
pub use formation::FormationCriterion;
pub use rupture::{Rupture, RuptureCriterion};
pub use viscous::{NormalViscous, Relative, TangentialViscous, Viscous, ViscousForce};

/// Vectors of positions, velocities and forces, in every part of wetdem.
pub type Vec3 = nalgebra::Vector3<f64>;

/// What particle i is bridged to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Partner {
    Sphere {
        radius: f64,
    },
    /// A plane, as far as the force laws are concerned.
    Wall,
}

/// What the bridge laws derive from a pair alone, at every step ([`Pair::constants`]): the
/// angles' trigonometry, R_h and R* with their inverses. Constant over a bridge's life, so
/// engines compute it once per bridge (with the capillary law's [`VolumeTerms`]) and hand it
/// to [`CapillaryLaw::force_with`] and [`Viscous::force_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairConstants {
    /// `cos theta_i + cos theta_j`
    pub cos_sum: f64,
    /// Sine and cosine of the mean angle `(theta_i + theta_j)/2`.
    pub sin_mean: f64,
    pub cos_mean: f64,
    /// [`Pair::r_h`] and `1 / R_h`.
    pub r_h: f64,
    pub inv_r_h: f64,
    /// [`Pair::r_star`] and `1 / R*`.
    pub r_star: f64,
    pub inv_r_star: f64,
}

/// The two bodies of one bridge. `theta_j` is the wall's contact angle for walls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub r_i: f64,
    pub partner: Partner,
    pub theta_i: f64,
    pub theta_j: f64,
}

impl Pair {
    pub fn spheres(r_i: f64, r_j: f64, theta_i: f64, theta_j: f64) -> Pair {
        Pair {
            r_i,
            partner: Partner::Sphere { radius: r_j },
            theta_i,
            theta_j,
        }
    }

    pub fn wall(r_i: f64, theta_i: f64, theta_w: f64) -> Pair {
        Pair {
            r_i,
            partner: Partner::Wall,
            theta_i,
            theta_j: theta_w,
        }
    }

    /// Radii positive and finite, angles finite: what every law needs. Laws return zero
    /// forces and a zero rupture gap for an invalid pair rather than NaN.
    pub fn is_valid(&self) -> bool {
        let radius_ok = |r: f64| r.is_finite() && r > 0.0;
        radius_ok(self.r_i)
            && match self.partner {
                Partner::Sphere { radius } => radius_ok(radius),
                Partner::Wall => true,
            }
            && self.theta_i.is_finite()
            && self.theta_j.is_finite()
    }

    /// Whether a bridge of `volume` between this pair is one the laws can evaluate: a valid
    /// pair and a finite volume above zero.
    pub fn could_hold(&self, volume: f64) -> bool {
        self.is_valid() && volume > 0.0 && volume.is_finite()
    }

    /// The same bridge seen from the other sphere (a wall pair is returned unchanged).
    pub fn swapped(&self) -> Pair {
        match self.partner {
            Partner::Sphere { radius } => {
                Pair::spheres(radius, self.r_i, self.theta_j, self.theta_i)
            }
            Partner::Wall => *self,
        }
    }

    /// `2 r_i r_j/(r_i + r_j)`; `r_i` for a wall.
    pub fn r_h(&self) -> f64 {
        match self.partner {
            Partner::Sphere { radius } => 2.0 * self.r_i * radius / (self.r_i + radius),
            Partner::Wall => self.r_i,
        }
    }

    /// `r_i r_j/(r_i + r_j)`; `r_i` for a wall.
    pub fn r_star(&self) -> f64 {
        match self.partner {
            Partner::Sphere { radius } => self.r_i * radius / (self.r_i + radius),
            Partner::Wall => self.r_i,
        }
    }

    /// R_h of the two-sphere laws, with a wall as the limit of an infinitely large sphere.
    pub fn sphere_equivalent_radius(&self) -> f64 {
        match self.partner {
            Partner::Sphere { .. } => self.r_h(),
            Partner::Wall => 2.0 * self.r_i,
        }
    }

    /// `(theta_i + theta_j)/2`.
    pub fn theta_mean(&self) -> f64 {
        0.5 * (self.theta_i + self.theta_j)
    }

    /// The pair's [`PairConstants`].
    pub fn constants(&self) -> PairConstants {
        let (sin_mean, cos_mean) = self.theta_mean().sin_cos();
        let (r_h, r_star) = (self.r_h(), self.r_star());
        PairConstants {
            cos_sum: self.theta_i.cos() + self.theta_j.cos(),
            sin_mean,
            cos_mean,
            r_h,
            inv_r_h: 1.0 / r_h,
            r_star,
            inv_r_star: 1.0 / r_star,
        }
    }

    /// `V* = V / R_h^3` (validation/models.md section 0; `V / r_i^3` for a wall).
    pub fn v_star(&self, volume: f64) -> f64 {
        volume / self.r_h().powi(3)
    }
}
