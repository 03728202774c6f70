//! The liquid and its bridge laws as a user sets them. A scene's `[liquid]` table and the
//! LIGGGHTS fix's keywords are this one type, with one table of defaults ([`default`]) and one
//! set of checks ([`LiquidSettings::check`]), so the two engines cannot drift apart.

use super::Laws;
use crate::bridge::transfer::{TransferError, TransferLaw, TransferTables};
use crate::bridge::{
    CapillaryModel, FormationCriterion, NormalViscous, Rupture, RuptureCriterion,
    TangentialViscous, Viscous,
};
use serde::{Deserialize, Serialize};

/// The defaults of every setting but the surface tension, which has none (README, "Liquid
/// settings"). A law left out is its kind's own default (`Default` of its enum).
pub mod default {
    /// [Pa s]: no viscous forces unless a viscosity is given.
    pub fn viscosity() -> f64 {
        0.0
    }
    /// [kg/m3]: water at 20 degrees C.
    pub fn density() -> f64 {
        998.2
    }
    /// S_min / R*, the lubrication cut-off of the viscous laws (validation/models.md).
    pub fn min_gap_factor() -> f64 {
        1e-3
    }
    /// Nodes in V* of each transfer-ratio table.
    pub fn transfer_points() -> usize {
        201
    }
}

/// Far more nodes than any accuracy needs: each is a solve when its table is filled.
const MOST_TRANSFER_POINTS: usize = 100_000;

/// Settings named as [`crate::bridge::Named`] spells the laws; the fix's keywords carry the
/// same names, but for `liquid_density` (`density`) and `viscous NORMAL TANGENTIAL`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LiquidSettings {
    /// [N/m]
    pub surface_tension: f64,
    /// [Pa s]
    #[serde(default = "default::viscosity")]
    pub viscosity: f64,
    /// [kg/m3]: turns a liquid mass (the moisture content) into a volume.
    #[serde(default = "default::density")]
    pub density: f64,
    #[serde(default)]
    pub capillary: CapillaryModel,
    #[serde(default)]
    pub viscous_normal: NormalViscous,
    #[serde(default)]
    pub viscous_tangential: TangentialViscous,
    #[serde(default)]
    pub rupture: RuptureCriterion,
    #[serde(default)]
    pub dynamic_rupture: bool,
    #[serde(default)]
    pub formation: FormationCriterion,
    /// S_min / R*.
    #[serde(default = "default::min_gap_factor")]
    pub min_gap_factor: f64,
    /// How a rupturing bridge's liquid is split.
    #[serde(default)]
    pub transfer: TransferLaw,
    /// Points of each transfer-ratio table over V*.
    #[serde(default = "default::transfer_points")]
    pub transfer_points: usize,
}

/// A setting out of its range: the field and the rule it breaks.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingFault {
    pub field: &'static str,
    pub message: String,
}

impl LiquidSettings {
    /// Every setting at its default, with this surface tension [N/m].
    pub fn new(surface_tension: f64) -> Self {
        LiquidSettings {
            surface_tension,
            viscosity: default::viscosity(),
            density: default::density(),
            capillary: CapillaryModel::default(),
            viscous_normal: NormalViscous::default(),
            viscous_tangential: TangentialViscous::default(),
            rupture: RuptureCriterion::default(),
            dynamic_rupture: false,
            formation: FormationCriterion::default(),
            min_gap_factor: default::min_gap_factor(),
            transfer: TransferLaw::default(),
            transfer_points: default::transfer_points(),
        }
    }

    /// \[m3\]: the liquid of a moisture content of `percent` (liquid mass over solids' mass, in
    /// percent) on `solids` kg of particles.
    pub fn moisture_volume(&self, percent: f64, solids: f64) -> f64 {
        percent / 100.0 * solids / self.density
    }

    /// The first setting out of its range, in declaration order.
    pub fn check(&self) -> Result<(), SettingFault> {
        let fault = |field, message: String| Err(SettingFault { field, message });
        let positive = |field, what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                fault(field, format!("{what} must be > 0 (got {v})"))
            }
        };
        positive(
            "surface_tension",
            "the surface tension (N/m)",
            self.surface_tension,
        )?;
        if !(self.viscosity.is_finite() && self.viscosity >= 0.0) {
            return fault(
                "viscosity",
                format!("the viscosity (Pa s) must be >= 0 (got {})", self.viscosity),
            );
        }
        positive("density", "the liquid density (kg/m3)", self.density)?;
        positive(
            "min_gap_factor",
            "the minimum gap factor (S_min / R*)",
            self.min_gap_factor,
        )?;
        if !(2..=MOST_TRANSFER_POINTS).contains(&self.transfer_points) {
            return fault(
                "transfer_points",
                format!(
                    "a transfer table has 2 to {MOST_TRANSFER_POINTS} points (got {})",
                    self.transfer_points
                ),
            );
        }
        Ok(())
    }

    /// The bridge laws (the Young-Laplace tables not built yet: they depend on the particles).
    pub fn laws(&self) -> Laws {
        Laws {
            capillary: self.capillary,
            tables: Default::default(),
            viscous: Viscous {
                eta: self.viscosity,
                normal: self.viscous_normal,
                tangential: self.viscous_tangential,
                s_min_factor: self.min_gap_factor,
            },
            rupture: Rupture {
                criterion: self.rupture,
                dynamic: self.dynamic_rupture,
            },
            formation: self.formation,
            sigma: self.surface_tension,
        }
    }

    /// The transfer ratios' tables, filled as bridges rupture.
    pub fn transfer_tables(&self) -> Result<TransferTables, TransferError> {
        Ok(TransferTables::new(self.transfer_points)?.with_law(self.transfer))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_with_only_the_surface_tension_takes_every_default() {
        let read: LiquidSettings = toml::from_str("surface_tension = 0.07").unwrap();
        assert_eq!(read, LiquidSettings::new(0.07));
    }

    #[test]
    fn the_checks_name_the_field_that_breaks_its_rule() {
        type Spoil = fn(&mut LiquidSettings);
        let cases: [(Spoil, &str); 6] = [
            (|s| s.surface_tension = 0.0, "surface_tension"),
            (|s| s.viscosity = -1.0, "viscosity"),
            (|s| s.density = f64::NAN, "density"),
            (|s| s.min_gap_factor = 0.0, "min_gap_factor"),
            (|s| s.transfer_points = 1, "transfer_points"),
            (|s| s.transfer_points = 1_000_000, "transfer_points"),
        ];
        assert_eq!(LiquidSettings::new(0.07).check(), Ok(()));
        for (spoil, field) in cases {
            let mut s = LiquidSettings::new(0.07);
            spoil(&mut s);
            assert_eq!(s.check().unwrap_err().field, field);
        }
    }
}
