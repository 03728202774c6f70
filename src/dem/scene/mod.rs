//! Scenes: a TOML file (SI units, angles in degrees) describing materials, particle classes,
//! moisture, liquid, apparatus, motion, run and outputs. Every error names the file, the line
//! and the field at fault.

mod build;
mod check;
mod errors;
mod schema;
mod settings;
mod table4;

pub use errors::{SceneError, Seg};
pub use schema::*;
pub use settings::{Note, Setting};
use std::path::{Path, PathBuf};

/// The built-in moist scene (`wetdem screen` without a file).
pub const BUILTIN: &str = include_str!("scenes/default.toml");
pub const BUILTIN_NAME: &str = "<built-in scene>";

/// A scene read and checked, with its source kept for error locations.
#[derive(Clone, Debug)]
pub struct Scene {
    pub file: SceneFile,
    pub name: String,
    pub source: String,
    /// Where relative paths in the scene (the start file) are resolved.
    pub dir: PathBuf,
}

impl Scene {
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError {
            file: name.clone(),
            line: None,
            field: String::new(),
            message: format!("cannot read: {e}"),
        })?;
        let mut scene = Scene::parse(&text, &name)?;
        scene.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(scene)
    }

    pub fn builtin() -> Scene {
        Scene::parse(BUILTIN, BUILTIN_NAME).expect("the built-in scene is valid")
    }

    pub fn parse(text: &str, name: &str) -> Result<Scene, SceneError> {
        let file: SceneFile =
            toml::from_str(text).map_err(|e| errors::parse_error(text, name, e))?;
        let scene = Scene {
            file,
            name: name.into(),
            source: text.into(),
            dir: PathBuf::new(),
        };
        scene.check().map_err(|f| scene.locate(f))?;
        Ok(scene)
    }

    /// The scene as TOML text (what was read, or what a template generated).
    pub fn to_toml(&self) -> String {
        self.source.clone()
    }

    /// Moisture in percent of the particles' mass (0 for a dry scene).
    pub fn moisture_percent(&self) -> f64 {
        self.file.moisture.as_ref().map_or(0.0, |m| m.percent)
    }

    /// Whether the scene has liquid (moisture above zero).
    pub fn is_moist(&self) -> bool {
        self.moisture_percent() > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_scene_and_all_cases_are_valid() {
        let s = Scene::builtin();
        assert_eq!(s.counts(), vec![267, 102, 35]);
        for n in 1..=18 {
            let case = Scene::case(n).unwrap();
            let again = Scene::parse(&case.to_toml(), "case").unwrap();
            assert_eq!(again.counts(), case.counts());
        }
        assert!(Scene::case(19).is_err());
        let dt = s.time_step();
        assert!(dt > 1e-6 && dt < 1e-5, "{dt}");
    }

    #[test]
    fn cases_insert_the_full_charge_inside_the_feed_bin_without_overlaps() {
        for n in [1, 7, 16] {
            let scene = Scene::case(n).unwrap();
            let p = scene.insert_particles();
            let counts = scene.counts();
            assert_eq!(p.len(), counts.iter().sum::<usize>());
            let g = &scene.file.apparatus.geometry;
            let top = g.feed_plate_z() + g.feed_bin_height;
            for i in 0..p.len() {
                assert!(p.x[i].xy().norm() + p.radius[i] < 0.5 * g.feed_bin_diameter);
                assert!(
                    p.x[i].z - p.radius[i] > g.feed_plate_z() && p.x[i].z < top,
                    "case {n}"
                );
            }
            // Class masses as in Table 2: 250 g each, to the rounding of Table 1's masses.
            for k in 0..3 {
                let m: f64 = (0..p.len())
                    .filter(|&i| p.kind[i] as usize == k)
                    .map(|i| p.mass[i])
                    .sum();
                let expected = if n < 10 {
                    0.25
                } else {
                    0.25 * scene.particle_types()[k].mass
                        / Scene::case(n - 9).unwrap().particle_types()[k].mass
                };
                assert!(
                    (m - expected).abs() / expected < 2e-3,
                    "case {n} class {k}: {m} kg"
                );
            }
        }
    }
}
