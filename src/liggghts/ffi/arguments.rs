//! The fix's arguments, `fix ID group liquidbridge KEYWORD VALUES ...` (README, "LIGGGHTS
//! fix"): which keywords there are, how many values each takes and what it sets. The liquid's
//! keywords fill the scenes' [`LiquidSettings`] under their names, checked by its checks.

use super::{InitialLiquid, WetdemFix};
use std::ffi::CString;
use wetdem_core::bridge::{contact_angle, Named, UnknownName};
use wetdem_core::liquid::LiquidSettings;

/// How many values follow a keyword.
#[derive(Clone, Copy)]
enum Values {
    One,
    /// `viscous NORMAL TANGENTIAL`, or `viscous off` for both.
    Viscous,
    /// One per atom type.
    PerType,
    /// One per wall of the `walls` keyword before it.
    PerWall,
    /// Every word up to the next keyword, at least one (of what).
    List(&'static str),
}

/// Every keyword, in the order the fix's usage lists them.
const KEYWORDS: [(&str, Values); 22] = [
    ("capillary", Values::One),
    ("viscous", Values::Viscous),
    ("viscosity", Values::One),
    ("surface_tension", Values::One),
    ("contact_angle", Values::PerType),
    ("rupture", Values::One),
    ("dynamic_rupture", Values::One),
    ("formation", Values::One),
    ("min_gap_factor", Values::One),
    ("film_thickness", Values::One),
    ("liquid_content", Values::One),
    ("liquid_content_per_particle", Values::One),
    ("liquid_volume", Values::One),
    ("liquid_density", Values::One),
    ("walls", Values::List("fix mesh/surface ID")),
    ("wall_contact_angle", Values::One),
    ("wall_film", Values::One),
    ("wire_radius", Values::PerWall),
    ("transfer", Values::One),
    ("transfer_points", Values::One),
    ("reach", Values::One),
    ("radii", Values::List("radius (m)")),
];

/// The keyword that sets a [`LiquidSettings`] field.
fn keyword_of(field: &'static str) -> &'static str {
    match field {
        "density" => "liquid_density",
        "viscous_normal" | "viscous_tangential" => "viscous",
        other => other,
    }
}

fn is_keyword(word: &str) -> bool {
    KEYWORDS.iter().any(|(k, _)| *k == word)
}

/// The words after the fix's style name as keywords with their values, in the given order.
fn split<'a, 'w>(
    words: &'w [&'a str],
    ntypes: usize,
) -> Result<Vec<(&'a str, &'w [&'a str])>, String> {
    let mut given = Vec::new();
    let mut walls = 0;
    let mut k = 0;
    while k < words.len() {
        let key = words[k];
        let Some(&(_, values)) = KEYWORDS.iter().find(|(name, _)| *name == key) else {
            let names: Vec<&str> = KEYWORDS.iter().map(|(name, _)| *name).collect();
            return Err(format!(
                "unknown keyword '{key}' (keywords: {})",
                names.join(" ")
            ));
        };
        let rest = &words[k + 1..];
        let n = match values {
            Values::One => 1,
            Values::Viscous => match rest.first() {
                Some(&"off") => 1,
                _ => 2,
            },
            Values::PerType => ntypes,
            Values::PerWall if walls == 0 => {
                return Err(format!(
                    "keyword '{key}' comes after 'walls' (one radius per wall)"
                ))
            }
            Values::PerWall => walls,
            Values::List(what) => match rest.iter().take_while(|w| !is_keyword(w)).count() {
                0 => return Err(format!("keyword '{key}' needs at least one {what}")),
                n => n,
            },
        };
        if rest.len() < n {
            let plural = if n == 1 { "" } else { "s" };
            return Err(format!("keyword '{key}' needs {n} value{plural}"));
        }
        if key == "walls" {
            walls = n;
        }
        given.push((key, &rest[..n]));
        k += 1 + n;
    }
    Ok(given)
}

fn number(key: &str, text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("keyword '{key}' expects a number, got '{text}'")),
    }
}

fn named<T: Named>(text: &str) -> Result<T, String> {
    T::from_name(text).map_err(|e: UnknownName| e.to_string())
}

fn non_negative(what: &str, v: f64) -> Result<f64, String> {
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{what} must be >= 0 (got {v})"))
    }
}

/// Each of `values` as a length that satisfies `valid`, else the first that does not.
fn lengths(
    key: &str,
    values: &[&str],
    valid: impl Fn(f64) -> bool,
    rule: &str,
) -> Result<Vec<f64>, String> {
    values
        .iter()
        .map(|text| match number(key, text)? {
            v if valid(v) => Ok(v),
            v => Err(format!("{rule}, got {v}")),
        })
        .collect()
}

impl WetdemFix {
    /// Configures the fix from the words after its style name, for `ntypes` atom types; the
    /// error names the keyword.
    pub(super) fn configure(&mut self, words: &[&str], ntypes: usize) -> Result<(), String> {
        let given = split(words, ntypes)?;
        let Some(&(key, sigma)) = given.iter().find(|(k, _)| *k == "surface_tension") else {
            return Err("keyword 'surface_tension' is required".into());
        };
        let mut settings = LiquidSettings::new(number(key, sigma[0])?);
        for &(key, values) in &given {
            self.set(&mut settings, key, values)?;
        }
        settings
            .check()
            .map_err(|f| format!("keyword '{}': {}", keyword_of(f.field), f.message))?;
        if self.theta.len() != ntypes {
            return Err(format!(
                "keyword 'contact_angle' is required, with one angle (degrees) per atom type ({ntypes})"
            ));
        }
        self.finish(settings)
    }

    /// What one keyword sets: `settings` for the liquid's, the fix itself for the rest.
    fn set(
        &mut self,
        settings: &mut LiquidSettings,
        key: &str,
        values: &[&str],
    ) -> Result<(), String> {
        let at = |e: String| format!("keyword '{key}': {e}");
        let one = || values[0];
        let num = || number(key, one());
        match key {
            "surface_tension" => settings.surface_tension = num()?,
            "viscosity" => settings.viscosity = num()?,
            "liquid_density" => settings.density = num()?,
            "min_gap_factor" => settings.min_gap_factor = num()?,
            "capillary" => settings.capillary = named(one()).map_err(at)?,
            "rupture" => settings.rupture = named(one()).map_err(at)?,
            "formation" => settings.formation = named(one()).map_err(at)?,
            "transfer" => settings.transfer = named(one()).map_err(at)?,
            "dynamic_rupture" => {
                settings.dynamic_rupture = match one() {
                    "yes" => true,
                    "no" => false,
                    other => return Err(at(format!("expected yes or no, got `{other}`"))),
                }
            }
            "viscous" => {
                let (normal, tangential) = match values {
                    [off] => (*off, *off),
                    [normal, tangential, ..] => (*normal, *tangential),
                    [] => unreachable!("split gives viscous one or two values"),
                };
                settings.viscous_normal = named(normal).map_err(at)?;
                settings.viscous_tangential = named(tangential).map_err(at)?;
            }
            "transfer_points" => {
                let v = num()?;
                if !(v >= 1.0 && v.fract() == 0.0) {
                    return Err(at(format!(
                        "a transfer table has a whole number of points (got {v})"
                    )));
                }
                // Saturates for huge values, which the settings' check refuses.
                settings.transfer_points = v as usize;
            }
            "contact_angle" => {
                self.theta = values
                    .iter()
                    .map(|text| contact_angle(number(key, text)?))
                    .collect::<Result<_, String>>()
                    .map_err(at)?;
            }
            "wall_contact_angle" => self.theta_wall = contact_angle(num()?).map_err(at)?,
            "wall_film" => {
                self.wall_film = non_negative("the wall film thickness (m)", num()?).map_err(at)?
            }
            "film_thickness" => {
                self.initial = InitialLiquid::FilmThickness(
                    non_negative("the film thickness (m)", num()?).map_err(at)?,
                )
            }
            "liquid_content" => {
                self.initial = InitialLiquid::ChargePercent {
                    percent: non_negative(
                        "the liquid content (% of the particles' total mass)",
                        num()?,
                    )
                    .map_err(at)?,
                    film: None,
                }
            }
            "liquid_content_per_particle" => {
                self.initial = InitialLiquid::MassPercent(
                    non_negative("the liquid content (% of each particle's mass)", num()?)
                        .map_err(at)?,
                )
            }
            "liquid_volume" => {
                self.initial = InitialLiquid::Volume(
                    non_negative("the liquid volume (m3)", num()?).map_err(at)?,
                )
            }
            "walls" => {
                self.walls = values
                    .iter()
                    .map(|id| {
                        CString::new(*id)
                            .map_err(|_| at(format!("a wall ID holds a NUL byte: {id:?}")))
                    })
                    .collect::<Result<_, String>>()?
            }
            "wire_radius" => {
                self.wire_radius = lengths(
                    key,
                    values,
                    |r| r >= 0.0,
                    "a wire radius is >= 0 (m; 0 for a plane)",
                )
                .map_err(at)?
            }
            "radii" => {
                self.radii = lengths(
                    key,
                    values,
                    |r| r > 0.0,
                    "a particle radius is positive (m)",
                )
                .map_err(at)?
            }
            "reach" => {
                self.reach = match num()? {
                    r if r >= 1.0 => r,
                    r => return Err(format!("keyword 'reach' must be >= 1 (got {r})")),
                }
            }
            _ => unreachable!("split passes only the keywords of KEYWORDS"),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn configure(args: &str) -> Result<WetdemFix, String> {
        let words: Vec<&str> = args.split_whitespace().collect();
        let mut fix = WetdemFix::default();
        fix.configure(&words, 2).map(|()| fix)
    }

    #[test]
    fn the_liquid_keywords_left_out_take_the_scenes_defaults() {
        let fix = configure("surface_tension 0.07 contact_angle 30 40").unwrap();
        let scene_side = LiquidSettings::new(0.07);
        assert_eq!(fix.settings.density, scene_side.density);
        assert_eq!(fix.laws.viscous, scene_side.laws().viscous);
        assert_eq!(fix.transfer.points(), scene_side.transfer_points);
    }

    #[test]
    fn keywords_set_what_they_name_whatever_their_order() {
        let fix = configure(
            "walls a b wire_radius 0 0.0005 viscous off contact_angle 30 40 \
             liquid_density 1000 surface_tension 0.05 radii 0.001 reach 3",
        )
        .unwrap();
        assert_eq!(
            fix.walls,
            [CString::new("a").unwrap(), CString::new("b").unwrap()]
        );
        assert_eq!(fix.wire_radius, [0.0, 0.0005]);
        assert_eq!(fix.radii, [0.001]);
        assert_eq!(fix.reach, 3.0);
        assert_eq!(fix.settings.density, 1000.0);
        assert_eq!(fix.laws.sigma, 0.05);
        assert!(!fix.laws.viscous.is_active());
    }

    #[test]
    fn a_setting_out_of_range_names_its_keyword() {
        let ok = "surface_tension 0.07 contact_angle 30 40";
        for (extra, expected) in [
            (
                "liquid_density 0",
                "keyword 'liquid_density': the liquid density (kg/m3) must be > 0",
            ),
            (
                "min_gap_factor -1",
                "keyword 'min_gap_factor': the minimum gap factor",
            ),
            (
                "transfer_points 1",
                "keyword 'transfer_points': a transfer table has 2 to",
            ),
            (
                "transfer_points 2.5",
                "keyword 'transfer_points': a transfer table has a whole number",
            ),
            (
                "viscous stokes goldman",
                "keyword 'viscous': unknown normal viscous law `stokes`",
            ),
            (
                "viscosity inf",
                "keyword 'viscosity' expects a number, got 'inf'",
            ),
        ] {
            let error = configure(&format!("{ok} {extra}")).err().unwrap();
            assert!(error.starts_with(expected), "{extra}: {error}");
        }
    }
}
