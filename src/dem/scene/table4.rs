//! The study's 18 Table 4 cases as scenes: the built-in template with the data of
//! `scenes/table4.toml`.

use super::settings::{comment_text, Note, Setting};
use super::Scene;
use serde::Deserialize;
use std::collections::BTreeMap;
use toml_edit::{Array, DocumentMut};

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
    sieve: Table4Sieve,
    stroke: Table4Stroke,
    rupture: Table4Rupture,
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
struct Table4Sieve {
    diameter: f64,
    frame_height: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Stroke {
    vertical_per_set_mm: f64,
    horizontal: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table4Rupture {
    dynamic: bool,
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
        let title = format!(
            "Table 4 case {n}: {} {}/{}/{} mm, a = {} mm, A = {} mm, M = {} %",
            c.material,
            sizes[0],
            sizes[1],
            sizes[2],
            c.aperture_mm,
            c.amplitude_mm,
            c.moisture_percent
        );
        let mut settings = vec![
            Setting::new("title", title.as_str()),
            Setting::new("particles.material", c.material.as_str()),
            Setting::new("particles.scale", 1.0),
        ];
        let names = ["small", "near-mesh", "large"];
        for (k, name) in names.iter().enumerate() {
            let class = |key: &str| format!("particles.class.{k}.{key}");
            settings.extend([
                Setting::new(&class("name"), *name),
                Setting::new(&class("diameter"), sizes[k] as f64 * 1e-3),
                Setting::new(&class("mass"), mass_g(sizes[k])? * 1e-3),
                Setting::new(&class("count"), i64::from(count(sizes[k])?)),
            ]);
        }
        let stroke = [
            table.stroke.horizontal,
            0.0,
            table.stroke.vertical_per_set_mm * c.amplitude_mm,
        ];
        settings.extend([
            Setting::new("apparatus.aperture", c.aperture_mm * 1e-3),
            Setting::new("apparatus.wire_diameter", wire_diameter),
            Setting::new("apparatus.sieve_diameter", table.sieve.diameter),
            Setting::new("apparatus.frame_height", table.sieve.frame_height),
            Setting::new("motion.amplitude", stroke.into_iter().collect::<Array>()),
            Setting::new("moisture.percent", c.moisture_percent),
            Setting::new("liquid.dynamic_rupture", table.rupture.dynamic),
            Setting::new("run.duration", table.run.duration),
            Setting::new("run.release", table.run.release),
            Setting::new("apparatus.feed_bin_height", table.run.feed_bin_height),
            Setting::new("run.steps_per_contact", table.run.steps_per_contact),
            Setting::new("output.dump_interval", table.run.dump_interval),
            Setting::new("output.sample_interval", table.run.sample_interval),
        ]);
        Scene::builtin()
            .derived(
                &settings,
                &paper_words(),
                &format!(
                    "{title}\n\
                     `wetdem screen --case {n}`: the built-in scene with the data of\n\
                     {TABLE4_NAME}, whose words from the paper stand beside\n\
                     the values they set. SI units; angles in degrees."
                ),
                &format!("<Table 4 case {n}>"),
            )
            .map_err(|e| e.to_string())
    }
}

/// What the Table 4 data says of the values a case sets, as the case scene's comments: the
/// comments of `scenes/table4.toml`, each above the scene key its data becomes.
fn paper_words() -> Vec<Note> {
    let doc: DocumentMut = TABLE4.parse().expect("the Table 4 data is valid");
    let table = |path: &[&str]| {
        path.iter()
            .fold(doc.as_item(), |item, key| &item[*key])
            .as_table()
            .expect("a table of the Table 4 data")
    };
    let on_key = |path: &[&str], key: &str| {
        comment_text(
            table(path)
                .key(key)
                .expect("a key of the Table 4 data")
                .leaf_decor(),
        )
    };
    let first = |list: &str| {
        doc[list]
            .as_array_of_tables()
            .and_then(|list| list.get(0))
            .expect("a list of the Table 4 data")
    };
    let (screen, case) = (first("screen"), first("case"));
    vec![
        Note::new(
            "particles",
            &format!(
                "{}\n{}",
                comment_text(table(&["mass_g", "POM"]).decor()),
                comment_text(table(&["count"]).decor())
            ),
        ),
        Note::new("apparatus.aperture", &comment_text(screen.decor())),
        Note::new(
            "apparatus.sieve_diameter",
            &comment_text(table(&["sieve"]).decor()),
        ),
        Note::new("motion", &comment_text(table(&["stroke"]).decor())),
        Note::new(
            "liquid.dynamic_rupture",
            &comment_text(table(&["rupture"]).decor()),
        ),
        Note::new("moisture.percent", &comment_text(case.decor())),
        Note::new("run.release", &on_key(&["run"], "release")),
        Note::new("run.duration", &on_key(&["run"], "duration")),
        Note::new(
            "apparatus.feed_bin_height",
            &on_key(&["run"], "feed_bin_height"),
        ),
        Note::new(
            "run.steps_per_contact",
            &on_key(&["run"], "steps_per_contact"),
        ),
    ]
}
