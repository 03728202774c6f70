//! The study's 18 Table 4 cases as scenes: the built-in template with the data of
//! `scenes/table4.toml`.

use super::schema::{ClassSpec, MoistureSpec};
use super::Scene;
use serde::Deserialize;
use std::collections::BTreeMap;

/// The 18 cases of the study's Table 4 and the data of its Tables 1 and 2 they use, with the
/// paper's words beside every choice its text leaves open.
pub const TABLE4: &str = include_str!("scenes/table4.toml");
const TABLE4_NAME: &str = "src/dem/scene/scenes/table4.toml";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4 {
    /// Mass per sphere [g] by material, then by diameter [mm].
    mass_g: BTreeMap<String, BTreeMap<String, f64>>,
    /// Spheres per class by diameter [mm].
    count: BTreeMap<String, u32>,
    screen: Vec<Table4Screen>,
    stroke: Table4Stroke,
    run: Table4Run,
    case: Vec<Table4Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Screen {
    aperture_mm: f64,
    wire_diameter: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Stroke {
    vertical_per_set_mm: f64,
    horizontal: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Run {
    release: f64,
    duration: f64,
    feed_bin_height: f64,
    steps_per_contact: f64,
    dump_interval: f64,
    sample_interval: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Case {
    material: String,
    diameters_mm: [u8; 3],
    aperture_mm: f64,
    amplitude_mm: f64,
    moisture_percent: f64,
}

impl Scene {
    /// One of the paper's 18 Table 4 cases, from the built-in template at full scale and 20 s.
    pub fn case(n: usize) -> Result<Scene, String> {
        let table: Table4 = toml::from_str(TABLE4).expect("the Table 4 data is valid");
        let c = table
            .case
            .get(n.wrapping_sub(1))
            .ok_or_else(|| format!("--case takes 1 to 18 (Table 4), got {n}"))?;
        let sizes = c.diameters_mm;
        let missing = |what: &str| format!("{TABLE4_NAME}: no {what} for case {n}");
        let mass_g = |d: u8| {
            table
                .mass_g
                .get(&c.material)
                .and_then(|m| m.get(&d.to_string()))
                .copied()
                .ok_or_else(|| missing(&format!("{} mass of {d} mm", c.material)))
        };
        let count = |d: u8| {
            table
                .count
                .get(&d.to_string())
                .copied()
                .ok_or_else(|| missing(&format!("count of {d} mm")))
        };
        let wire_diameter = table
            .screen
            .iter()
            .find(|s| s.aperture_mm == c.aperture_mm)
            .map(|s| s.wire_diameter)
            .ok_or_else(|| missing("wire diameter"))?;
        let mut file = Scene::builtin().file;
        let f = &mut file;

        f.title = Some(format!(
            "Table 4 case {n}: {} {}/{}/{} mm, a = {} mm, A = {} mm, M = {} %",
            c.material,
            sizes[0],
            sizes[1],
            sizes[2],
            c.aperture_mm,
            c.amplitude_mm,
            c.moisture_percent
        ));
        f.particles.material = c.material.clone();
        f.particles.scale = 1.0;
        let names = ["small", "near-mesh", "large"];
        f.particles.class = (0..3)
            .map(|k| {
                Ok(ClassSpec {
                    name: names[k].into(),
                    diameter: sizes[k] as f64 * 1e-3,
                    mass: Some(mass_g(sizes[k])? * 1e-3),
                    count: count(sizes[k])?,
                    material: None,
                })
            })
            .collect::<Result<_, String>>()?;
        f.apparatus.geometry.aperture = c.aperture_mm * 1e-3;
        f.apparatus.geometry.wire_diameter = wire_diameter;
        f.motion.amplitude = [
            table.stroke.horizontal,
            0.0,
            table.stroke.vertical_per_set_mm * c.amplitude_mm,
        ];
        f.moisture = Some(MoistureSpec {
            percent: c.moisture_percent,
        });
        f.run.duration = table.run.duration;
        f.run.release = table.run.release;
        f.apparatus.geometry.feed_bin_height = table.run.feed_bin_height;
        f.run.steps_per_contact = table.run.steps_per_contact;
        f.output.dump_interval = table.run.dump_interval;
        f.output.sample_interval = table.run.sample_interval;
        Scene::generated(
            &file,
            &format!("Generated from the built-in template: `wetdem screen --case {n}`."),
            &format!("<Table 4 case {n}>"),
        )
        .map_err(|e| e.to_string())
    }
}
