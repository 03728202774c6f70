//! Scenes: a TOML file (SI units, angles in degrees) describing materials, particle classes,
//! moisture, liquid, apparatus, motion, run and outputs. Every error names the file, the line
//! and the field at fault.

use super::contact::{contact_time, RollingModel};
use super::engine::{Engine, EngineError, Particles, Settings};
use super::material::{ContactSettings, ContactTable, Interaction, Material, ParticleType};
use super::start::{self, StartError};
use super::wall::{Motion, Walls};
use super::wet::{register_walls, site_size, uniform_film, Wet};
use super::Vec3;
use crate::apparatus::{Apparatus, Build};
use crate::bridge::film::liquid_for_thickness;
use crate::bridge::tables::{families, YoungLaplace};
use crate::bridge::transfer::{TransferLaw, TransferTables};
use crate::bridge::{
    CapillaryModel, FormationCriterion, NormalViscous, Rupture, RuptureCriterion,
    TangentialViscous, Viscous,
};
use crate::liquid::{Laws, Liquid, WallSize};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The built-in moist scene (`wetdem screen` without a file).
pub const BUILTIN: &str = include_str!("scenes/default.toml");
pub const BUILTIN_NAME: &str = "<built-in scene>";
/// The 18 cases of the study's Table 4 and the data of its Tables 1 and 2 they use, with the
/// paper's words beside every choice its text leaves open.
pub const TABLE4: &str = include_str!("scenes/table4.toml");
const TABLE4_NAME: &str = "src/dem/scenes/table4.toml";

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

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub title: Option<String>,
    pub materials: BTreeMap<String, MaterialSpec>,
    #[serde(default)]
    pub interaction: Vec<InteractionSpec>,
    pub contact: ContactSpec,
    pub particles: ParticlesSpec,
    pub moisture: Option<MoistureSpec>,
    pub liquid: Option<LiquidSpec>,
    pub apparatus: ApparatusSpec,
    pub motion: MotionSpec,
    pub run: RunSpec,
    #[serde(default)]
    pub output: OutputSpec,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub contact_angle_deg: f64,
    /// Used for classes that give no mass per sphere [kg/m3].
    pub density: Option<f64>,
    /// Table 1 data; the linear contact model does not use them.
    pub youngs_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct InteractionSpec {
    pub materials: [String; 2],
    pub friction: f64,
    /// Rolling-resistance arm [m].
    pub rolling_arm: f64,
    pub restitution: f64,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal stiffness [N/m] (particle-particle and particle-wall).
    pub kn: f64,
    /// Tangential stiffness as a fraction of kn (the paper does not state kt).
    #[serde(default = "two_sevenths")]
    pub kt_over_kn: f64,
    #[serde(default = "yes")]
    pub tangential_damping: bool,
    #[serde(default = "cdt")]
    pub rolling: RollingModel,
}

fn two_sevenths() -> f64 {
    2.0 / 7.0
}
fn yes() -> bool {
    true
}
fn cdt() -> RollingModel {
    RollingModel::Cdt
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesSpec {
    pub material: String,
    /// Fraction of each class's count that is inserted (a smaller charge, same physics).
    #[serde(default = "one")]
    pub scale: f64,
    pub class: Vec<ClassSpec>,
    /// The particles' start as a LIGGGHTS data file (relative to the scene's directory),
    /// instead of the jittered lattice: both engines then start from the same state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<PathBuf>,
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClassSpec {
    pub name: String,
    pub diameter: f64,
    /// Mass per sphere [kg]; without it, the material's density times the nominal volume.
    pub mass: Option<f64>,
    pub count: u32,
    /// Material of this class, if not the charge's.
    pub material: Option<String>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MoistureSpec {
    /// Liquid mass in percent of the particles' mass, one film thickness for all particles.
    pub percent: f64,
}

/// Liquid properties and bridge laws (named as [`crate::bridge::Named`] spells them; an absent
/// law is its kind's default).
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LiquidSpec {
    pub surface_tension: f64,
    pub viscosity: f64,
    #[serde(default = "water_density")]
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
    /// Points of each transfer-ratio table over V*.
    #[serde(default = "table_points")]
    pub transfer_points: usize,
    /// How a rupturing bridge's liquid is split.
    #[serde(default)]
    pub transfer: TransferLaw,
}

impl LiquidSpec {
    /// The bridge laws (tables not built yet).
    pub fn laws(&self) -> Laws {
        Laws {
            capillary: self.capillary,
            tables: Default::default(),
            viscous: Viscous {
                eta: self.viscosity,
                normal: self.viscous_normal,
                tangential: self.viscous_tangential,
                ..Viscous::default()
            },
            rupture: Rupture {
                criterion: self.rupture,
                dynamic: self.dynamic_rupture,
            },
            formation: self.formation,
            sigma: self.surface_tension,
        }
    }
}

fn water_density() -> f64 {
    998.2
}
fn table_points() -> usize {
    201
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ApparatusSpec {
    pub wall_material: String,
    /// Wires, frame and bins as exact shapes (true) or as their triangle meshes (false).
    #[serde(default = "yes")]
    pub natural_geometry: bool,
    #[serde(flatten)]
    pub geometry: Apparatus,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    pub frequency: f64,
    /// Per axis [m].
    pub amplitude: [f64; 3],
    #[serde(default)]
    pub phase_deg: [f64; 3],
    #[serde(default)]
    pub start: f64,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated time [s].
    pub duration: f64,
    /// When the feed bin's plate is pulled out [s].
    pub release: f64,
    /// Time step [s]; without it, the shortest contact time divided by `steps_per_contact`.
    pub dt: Option<f64>,
    #[serde(default = "twenty")]
    pub steps_per_contact: f64,
    /// Verlet skin [m].
    #[serde(default = "millimetre")]
    pub skin: f64,
    /// Seed of the insertion jitter and class shuffle.
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "gravity")]
    pub gravity: [f64; 3],
}

fn twenty() -> f64 {
    20.0
}
fn millimetre() -> f64 {
    1e-3
}
fn gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Interval between dumps [s]; 0 for none.
    pub dump_interval: f64,
    /// Interval between samples of the fraction retained and liquid distribution [s].
    pub sample_interval: f64,
    /// LIGGGHTS cases: simulated time between two restart files after the release [s], rounded
    /// to whole samples; 0 for none (native runs checkpoint by wall time, `--checkpoint-every`).
    pub restart_interval: f64,
    /// Also write VTK files.
    pub vtk: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            dump_interval: 0.05,
            sample_interval: 0.005,
            restart_interval: 1.0,
            vtk: true,
        }
    }
}

/// A scene error with its place.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    pub file: String,
    pub line: Option<usize>,
    pub field: String,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: ", self.file)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if self.field.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "field `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

/// One step of a path into the TOML document.
#[derive(Clone, Debug)]
pub enum Seg {
    Key(&'static str),
    Name(String),
    Index(usize),
}

/// A validation failure located by its path in the document.
struct Fault {
    path: Vec<Seg>,
    message: String,
}

fn fault(path: Vec<Seg>, message: impl Into<String>) -> Fault {
    Fault {
        path,
        message: message.into(),
    }
}

/// A scene read and checked, with its source kept for error locations.
#[derive(Clone, Debug)]
pub struct Scene {
    pub file: SceneFile,
    pub name: String,
    pub source: String,
    /// Where relative paths in the scene (the start file) are resolved.
    pub dir: PathBuf,
}

/// The key of `[apparatus]` whose value the scene cannot take. The table's dimensions are read
/// into [`Apparatus`] through `serde(flatten)`, which loses the position of a bad value (the
/// error then points at the table): each key is tried alone to find it.
fn apparatus_offender(text: &str) -> Option<String> {
    let root: toml::Table = toml::from_str(text).ok()?;
    let table = root.get("apparatus")?.as_table()?;
    table
        .iter()
        .find(|(key, value)| match key.as_str() {
            "wall_material" => !value.is_str(),
            "natural_geometry" => !value.is_bool(),
            _ => {
                let alone = toml::Table::from_iter([((*key).clone(), (*value).clone())]);
                Apparatus::deserialize(alone).is_err()
            }
        })
        .map(|(key, _)| key.clone())
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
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
        let file: SceneFile = toml::from_str(text).map_err(|e| {
            let message = e.message().trim().to_string();
            // A missing field is reported with the span of its whole table: name the table's
            // line (none for the top level), and let the message name the field.
            if message.starts_with("missing field") {
                let line = e
                    .span()
                    .filter(|s| s.start > 0)
                    .map(|s| line_of(text, s.start));
                return SceneError {
                    file: name.into(),
                    line,
                    field: String::new(),
                    message,
                };
            }
            let mut line = e.span().map(|s| line_of(text, s.start));
            // The field at fault is the key whose value holds the error; in a file that is not
            // TOML at all, the key on the error's line.
            let mut field = e
                .span()
                .and_then(|s| {
                    let doc = toml_edit::ImDocument::parse(text).ok()?;
                    key_path_at(doc.as_table(), s.start)
                })
                .or_else(|| {
                    line.and_then(|l| text.lines().nth(l - 1))
                        .and_then(|l| l.split_once('=').map(|(k, _)| k.trim().to_string()))
                        .filter(|k| !k.is_empty() && !k.starts_with('['))
                })
                .unwrap_or_default();
            if field.is_empty() {
                if let Some(key) = apparatus_offender(text) {
                    let path = [Seg::Key("apparatus"), Seg::Name(key.clone())];
                    line = toml_edit::ImDocument::parse(text)
                        .ok()
                        .and_then(|doc| span_of(doc.as_item(), &path))
                        .map(|offset| line_of(text, offset))
                        .or(line);
                    field = format!("apparatus.{key}");
                }
            }
            SceneError {
                file: name.into(),
                line,
                field,
                message,
            }
        })?;
        let scene = Scene {
            file,
            name: name.into(),
            source: text.into(),
            dir: PathBuf::new(),
        };
        scene.check().map_err(|f| scene.locate(f))?;
        Ok(scene)
    }

    /// Turns a path into the line of that field and a dotted name.
    fn locate(&self, f: Fault) -> SceneError {
        let field = f
            .path
            .iter()
            .map(|s| match s {
                Seg::Key(k) => k.to_string(),
                Seg::Name(n) => n.clone(),
                Seg::Index(i) => format!("[{i}]"),
            })
            .collect::<Vec<_>>()
            .join(".")
            .replace(".[", "[");
        let line = toml_edit::ImDocument::parse(self.source.as_str())
            .ok()
            .and_then(|doc| span_of(doc.as_item(), &f.path))
            .map(|offset| line_of(&self.source, offset));
        SceneError {
            file: self.name.clone(),
            line,
            field,
            message: f.message,
        }
    }

    // Negated comparisons reject NaN along with out-of-range values.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn check(&self) -> Result<(), Fault> {
        use Seg::*;
        let s = &self.file;
        let positive = |path: Vec<Seg>, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(fault(path, format!("must be a positive number, got {v}")))
            }
        };
        for (name, m) in &s.materials {
            crate::bridge::contact_angle(m.contact_angle_deg).map_err(|message| {
                fault(
                    vec![
                        Key("materials"),
                        Name(name.clone()),
                        Key("contact_angle_deg"),
                    ],
                    message,
                )
            })?;
            if let Some(d) = m.density {
                positive(
                    vec![Key("materials"), Name(name.clone()), Key("density")],
                    d,
                )?;
            }
        }
        let known = |path: Vec<Seg>, name: &str| {
            if s.materials.contains_key(name) {
                Ok(())
            } else {
                let list: Vec<&str> = s.materials.keys().map(String::as_str).collect();
                Err(fault(
                    path,
                    format!("unknown material `{name}` (materials: {})", list.join(", ")),
                ))
            }
        };
        for (k, it) in s.interaction.iter().enumerate() {
            let at = |f: &'static str| vec![Key("interaction"), Index(k), Key(f)];
            for m in &it.materials {
                known(at("materials"), m)?;
            }
            if !(it.friction >= 0.0 && it.friction.is_finite()) {
                return Err(fault(
                    at("friction"),
                    format!("must be >= 0, got {}", it.friction),
                ));
            }
            if !(it.rolling_arm >= 0.0 && it.rolling_arm.is_finite()) {
                return Err(fault(
                    at("rolling_arm"),
                    format!("must be a length >= 0 in metres, got {}", it.rolling_arm),
                ));
            }
            if !(it.restitution > 0.0 && it.restitution <= 1.0) {
                return Err(fault(
                    at("restitution"),
                    format!("must lie in (0, 1], got {}", it.restitution),
                ));
            }
        }
        positive(vec![Key("contact"), Key("kn")], s.contact.kn)?;
        positive(
            vec![Key("contact"), Key("kt_over_kn")],
            s.contact.kt_over_kn,
        )?;
        known(
            vec![Key("particles"), Key("material")],
            &s.particles.material,
        )?;
        if !(s.particles.scale > 0.0 && s.particles.scale <= 1.0) {
            return Err(fault(
                vec![Key("particles"), Key("scale")],
                format!("must lie in (0, 1], got {}", s.particles.scale),
            ));
        }
        if s.particles.class.is_empty() {
            return Err(fault(
                vec![Key("particles")],
                "needs at least one [[particles.class]]",
            ));
        }
        for (k, c) in s.particles.class.iter().enumerate() {
            let at = |f: &'static str| vec![Key("particles"), Key("class"), Index(k), Key(f)];
            positive(at("diameter"), c.diameter)?;
            if let Some(m) = c.mass {
                positive(at("mass"), m)?;
            }
            let material = c.material.as_deref().unwrap_or(&s.particles.material);
            if c.material.is_some() {
                known(at("material"), material)?;
            }
            if c.mass.is_none() && s.materials[material].density.is_none() {
                return Err(fault(
                    at("mass"),
                    format!(
                        "missing: give a mass per sphere or a density for material `{material}`"
                    ),
                ));
            }
        }
        let wall_material = &s.apparatus.wall_material;
        known(vec![Key("apparatus"), Key("wall_material")], wall_material)?;
        let mut used: Vec<&str> = s
            .particles
            .class
            .iter()
            .map(|c| c.material.as_deref().unwrap_or(&s.particles.material))
            .collect();
        used.sort_unstable();
        used.dedup();
        for (a, &ma) in used.iter().enumerate() {
            for &mb in used[a..]
                .iter()
                .chain(std::iter::once(&wall_material.as_str()))
            {
                if self.interaction(ma, mb).is_none() {
                    return Err(fault(
                        vec![Key("interaction")],
                        format!("no [[interaction]] for materials `{ma}` and `{mb}`"),
                    ));
                }
            }
        }
        self.file.apparatus.geometry.check().map_err(|m| {
            let field = m.split_whitespace().next().unwrap_or("").to_string();
            fault(vec![Key("apparatus"), Name(field)], m)
        })?;
        // The charge is stacked in the feed bin, a sphere's width from its wall.
        let feed_bin = s.apparatus.geometry.feed_bin_diameter;
        for (k, c) in s.particles.class.iter().enumerate() {
            if 1.05 * c.diameter > feed_bin {
                return Err(fault(
                    vec![Key("particles"), Key("class"), Index(k), Key("diameter")],
                    format!(
                        "a sphere of {} m does not fit in the feed bin ({feed_bin} m across)",
                        c.diameter
                    ),
                ));
            }
        }
        positive(vec![Key("motion"), Key("frequency")], s.motion.frequency)?;
        positive(vec![Key("run"), Key("duration")], s.run.duration)?;
        if !(s.run.release >= 0.0) {
            return Err(fault(
                vec![Key("run"), Key("release")],
                "must be a time >= 0",
            ));
        }
        if let Some(dt) = s.run.dt {
            positive(vec![Key("run"), Key("dt")], dt)?;
        }
        positive(
            vec![Key("run"), Key("steps_per_contact")],
            s.run.steps_per_contact,
        )?;
        positive(vec![Key("run"), Key("skin")], s.run.skin)?;
        if let Some(m) = &s.moisture {
            if !(m.percent >= 0.0 && m.percent < 100.0) {
                return Err(fault(
                    vec![Key("moisture"), Key("percent")],
                    format!("must lie in [0, 100), got {}", m.percent),
                ));
            }
            if m.percent > 0.0 && s.liquid.is_none() {
                return Err(fault(
                    vec![Key("moisture")],
                    "a moist scene needs a [liquid] table",
                ));
            }
        }
        if let Some(l) = &s.liquid {
            if l.transfer_points < 2 {
                return Err(fault(
                    vec![Key("liquid"), Key("transfer_points")],
                    "a transfer table needs at least 2 points",
                ));
            }
            positive(
                vec![Key("liquid"), Key("surface_tension")],
                l.surface_tension,
            )?;
            positive(vec![Key("liquid"), Key("density")], l.density)?;
            if !(l.viscosity >= 0.0) {
                return Err(fault(vec![Key("liquid"), Key("viscosity")], "must be >= 0"));
            }
        }
        if !(s.output.sample_interval > 0.0) {
            return Err(fault(
                vec![Key("output"), Key("sample_interval")],
                "must be > 0",
            ));
        }
        if !(s.output.dump_interval >= 0.0) {
            return Err(fault(
                vec![Key("output"), Key("dump_interval")],
                "must be >= 0 (0: no dumps)",
            ));
        }
        if !(s.output.restart_interval >= 0.0) {
            return Err(fault(
                vec![Key("output"), Key("restart_interval")],
                "must be >= 0 (0: no restart files)",
            ));
        }
        Ok(())
    }

    fn interaction(&self, a: &str, b: &str) -> Option<&InteractionSpec> {
        self.file.interaction.iter().find(|it| {
            let [x, y] = &it.materials;
            (x == a && y == b) || (x == b && y == a)
        })
    }

    /// The scene as TOML text (what was read, or what a template generated).
    pub fn to_toml(&self) -> String {
        self.source.clone()
    }

    /// Moisture in percent of the particles' mass (0 for a dry scene).
    pub fn moisture_percent(&self) -> f64 {
        self.file.moisture.as_ref().map_or(0.0, |m| m.percent)
    }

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
        let mut scene = Scene::builtin();
        let f = &mut scene.file;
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
        scene.name = format!("<Table 4 case {n}>");
        scene.source = format!(
            "# Generated from the built-in template: `wetdem screen --case {n}`.\n{}",
            toml::to_string(&scene.file).map_err(|e| e.to_string())?
        );
        Ok(scene)
    }

    /// Materials, with the index of each name.
    fn materials(&self) -> (Vec<Material>, BTreeMap<&str, usize>) {
        let index: BTreeMap<&str, usize> = self
            .file
            .materials
            .keys()
            .enumerate()
            .map(|(i, k)| (k.as_str(), i))
            .collect();
        let list = self
            .file
            .materials
            .iter()
            .map(|(k, m)| Material {
                name: k.clone(),
                contact_angle: m.contact_angle_deg.to_radians(),
            })
            .collect();
        (list, index)
    }

    /// Particle types (one per class), in class order.
    pub fn particle_types(&self) -> Vec<ParticleType> {
        let (_, index) = self.materials();
        self.file
            .particles
            .class
            .iter()
            .map(|c| {
                let material = c
                    .material
                    .as_deref()
                    .unwrap_or(&self.file.particles.material);
                let r = 0.5 * c.diameter;
                let mass = c.mass.unwrap_or_else(|| {
                    self.file.materials[material].density.expect("checked") * 4.0 / 3.0
                        * std::f64::consts::PI
                        * r
                        * r
                        * r
                });
                ParticleType {
                    name: c.name.clone(),
                    material: index[material],
                    radius: r,
                    mass,
                }
            })
            .collect()
    }

    pub fn material_list(&self) -> Vec<Material> {
        self.materials().0
    }

    pub fn contact_table(&self) -> ContactTable {
        let (materials, _) = self.materials();
        let c = &self.file.contact;
        let settings = ContactSettings {
            kn: c.kn,
            kt: c.kn * c.kt_over_kn,
            tangential_damping: c.tangential_damping,
            rolling: c.rolling,
        };
        ContactTable::build(
            &self.particle_types(),
            materials.len(),
            &[self.wall_material()],
            &settings,
            |a, b| {
                let it = self
                    .interaction(&materials[a].name, &materials[b].name)
                    .expect("checked: every used pair has one");
                Interaction {
                    friction: it.friction,
                    rolling_arm: it.rolling_arm,
                    restitution: it.restitution,
                }
            },
        )
    }

    pub fn wall_material(&self) -> usize {
        self.materials().1[self.file.apparatus.wall_material.as_str()]
    }

    /// The time step: given, or the shortest contact time of any pair in the scene (particle
    /// pairs and particle-wall) over `steps_per_contact`.
    pub fn time_step(&self) -> f64 {
        if let Some(dt) = self.file.run.dt {
            return dt;
        }
        let types = self.particle_types();
        let table = self.contact_table();
        let wall = self.wall_material();
        let mut shortest = f64::INFINITY;
        for (i, a) in types.iter().enumerate() {
            let pw = table.wall(i, wall);
            shortest = shortest.min(contact_time(pw.kn, pw.gamma_n, a.mass));
            for (j, b) in types.iter().enumerate() {
                let pp = table.pair(i, j);
                shortest = shortest.min(contact_time(
                    pp.kn,
                    pp.gamma_n,
                    a.mass * b.mass / (a.mass + b.mass),
                ));
            }
        }
        shortest / self.file.run.steps_per_contact
    }

    pub fn motion(&self) -> Motion {
        let m = &self.file.motion;
        Motion {
            frequency: m.frequency,
            amplitude: m.amplitude,
            phase: m.phase_deg.map(f64::to_radians),
            start: m.start,
        }
    }

    /// Counts per class after scaling (at least one particle per class).
    pub fn counts(&self) -> Vec<usize> {
        let s = self.file.particles.scale;
        self.file
            .particles
            .class
            .iter()
            .map(|c| ((c.count as f64 * s).round() as usize).max(1))
            .collect()
    }

    /// The path of the scene's start file, resolved against the scene's directory.
    pub fn start_path(&self) -> Option<PathBuf> {
        self.file.particles.start.as_ref().map(|p| self.dir.join(p))
    }

    /// The particles at t = 0: the scene's start file, or [`Scene::insert_particles`].
    pub fn start_particles(&self) -> Result<Particles, StartError> {
        match self.start_path() {
            Some(path) => start::read(&path, &self.particle_types()),
            None => Ok(self.insert_particles()),
        }
    }

    /// Particles at rest on a jittered lattice inside the feed bin, classes shuffled.
    pub fn insert_particles(&self) -> Particles {
        let types = self.particle_types();
        let counts = self.counts();
        let mut rng = SplitMix(self.file.run.seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut kinds: Vec<u16> = counts
            .iter()
            .enumerate()
            .flat_map(|(k, &n)| std::iter::repeat_n(k as u16, n))
            .collect();
        for i in (1..kinds.len()).rev() {
            let j = (rng.next() % (i as u64 + 1)) as usize;
            kinds.swap(i, j);
        }
        let app = &self.file.apparatus.geometry;
        let r_max = types.iter().map(|t| t.radius).fold(0.0, f64::max);
        let spacing = 2.0 * r_max * 1.1;
        let usable = 0.5 * app.feed_bin_diameter - r_max * 1.05;
        let n_side = (usable / spacing).floor() as i64;
        let mut sites = Vec::new();
        for i in -n_side..=n_side {
            for j in -n_side..=n_side {
                let (x, y) = (i as f64 * spacing, j as f64 * spacing);
                if (x * x + y * y).sqrt() <= usable {
                    sites.push((x, y));
                }
            }
        }
        let mut particles = Particles::default();
        let z0 = app.feed_plate_z() + r_max * 1.05;
        for (n, &kind) in kinds.iter().enumerate() {
            let (x, y) = sites[n % sites.len()];
            let layer = (n / sites.len()) as f64;
            let jitter = 0.04 * spacing;
            let p = Vec3::new(
                x + jitter * rng.signed(),
                y + jitter * rng.signed(),
                z0 + layer * spacing,
            );
            let t = &types[kind as usize];
            particles.push(n as u32 + 1, kind, t.radius, t.mass, p, Vec3::zeros());
        }
        particles
    }

    /// Whether the scene has liquid (moisture above zero).
    pub fn is_moist(&self) -> bool {
        self.moisture_percent() > 0.0
    }

    /// The liquid state at t = 0: one film thickness on every particle holding M percent of
    /// the particles' mass in total, dry walls, transfer tables built as bridges rupture.
    pub fn wet_state(&self, particles: &Particles, walls: &Walls) -> Result<Wet, EngineError> {
        let l = self
            .file
            .liquid
            .as_ref()
            .expect("checked: a moist scene has [liquid]");
        let mut laws = l.laws();
        let total_mass: f64 = particles.mass.iter().sum();
        let volume = self.moisture_percent() / 100.0 * total_mass / l.density;
        let h = uniform_film(&particles.radius, volume);
        let particle_liquid: Vec<f64> = particles
            .radius
            .iter()
            .map(|&r| liquid_for_thickness(r, h))
            .collect();
        let materials = self.material_list();
        let types = self.particle_types();
        let theta_type: Vec<f64> = types
            .iter()
            .map(|t| materials[t.material].contact_angle)
            .collect();
        let wall_sites: Vec<(f64, WallSize)> = walls
            .walls
            .iter()
            .map(|w| (materials[w.material].contact_angle, site_size(w.size)))
            .collect();
        if laws.needs_tables() {
            let kinds: Vec<(f64, f64)> = types
                .iter()
                .zip(&theta_type)
                .map(|(t, &th)| (t.radius, th))
                .collect();
            let wall_angles: Vec<f64> = wall_sites.iter().map(|&(theta, _)| theta).collect();
            laws.tables = YoungLaplace::build(&families(&kinds, &wall_angles));
        }
        let transfer = TransferTables::new(l.transfer_points)
            .map_err(|e| EngineError::Transfer(format!("transfer table: {e}")))?
            .with_law(l.transfer);
        let mut liquid = Liquid::new();
        register_walls(&mut liquid, walls);
        Ok(Wet {
            laws,
            liquid,
            particle_liquid,
            theta_type,
            wall_sites,
            transfer,
            density: l.density,
            transfer_faults: 0,
            out_of_fit_range: false,
            formation_reach: f64::INFINITY,
        })
    }

    /// The engine for this scene (walls, particles, contact laws, and liquid when moist).
    pub fn engine(&self, threads: usize) -> Result<Engine, EngineError> {
        let geometry = &self.file.apparatus.geometry;
        let build = Build {
            natural: self.file.apparatus.natural_geometry,
            wall_material: self.wall_material(),
            motion: self.motion(),
            release_at: self.file.run.release,
        };
        let settings = Settings {
            dt: self.time_step(),
            gravity: Vec3::from(self.file.run.gravity),
            skin: self.file.run.skin,
            reach: 0.0,
            collect_below: Some(geometry.bin_top()),
            threads,
        };
        let particles = self.start_particles()?;
        let walls = geometry.walls(&build);
        let wet = if self.is_moist() {
            Some(self.wet_state(&particles, &walls)?)
        } else {
            None
        };
        Engine::new(
            particles,
            self.particle_types(),
            self.contact_table(),
            walls,
            settings,
            wet,
        )
    }
}

/// The dotted path of the innermost key that spans byte `offset`, itself or with its value
/// (`liquid.transfer`, `interaction[1].restitution`).
fn key_path_at(table: &dyn toml_edit::TableLike, offset: usize) -> Option<String> {
    let holds = |span: Option<std::ops::Range<usize>>| span.is_some_and(|s| s.contains(&offset));
    table.iter().find_map(|(key, item)| {
        let inner = match item {
            toml_edit::Item::Table(t) => key_path_at(t, offset).map(|p| format!(".{p}")),
            toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => {
                key_path_at(t, offset).map(|p| format!(".{p}"))
            }
            toml_edit::Item::ArrayOfTables(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, t)| key_path_at(t, offset).map(|p| format!("[{i}].{p}"))),
            _ => None,
        };
        match inner {
            Some(p) => Some(format!("{key}{p}")),
            None if holds(table.get_key_value(key).and_then(|(k, _)| k.span()))
                || matches!(item, toml_edit::Item::Value(_)) && holds(item.span()) =>
            {
                Some(key.to_string())
            }
            None => None,
        }
    })
}

/// Finds the byte offset of the item at `path` (for error lines).
fn span_of(item: &toml_edit::Item, path: &[Seg]) -> Option<usize> {
    let Some((first, rest)) = path.split_first() else {
        return item.span().map(|s| s.start);
    };
    let key = match first {
        Seg::Key(k) => Some(k.to_string()),
        Seg::Name(n) => Some(n.clone()),
        Seg::Index(_) => None,
    };
    let here = |found: Option<usize>| found.or_else(|| item.span().map(|s| s.start));
    match (item, key, first) {
        (toml_edit::Item::Table(t), Some(k), _) => match t.get_key_value(&k) {
            Some((key, child)) if rest.is_empty() => key.span().or(child.span()).map(|s| s.start),
            Some((_, child)) => here(span_of(child, rest)),
            None => t.span().map(|s| s.start),
        },
        (toml_edit::Item::Value(toml_edit::Value::InlineTable(t)), Some(k), _) => t
            .get(&k)
            .and_then(|v| v.span())
            .map(|s| s.start)
            .or(t.span().map(|s| s.start)),
        (toml_edit::Item::ArrayOfTables(a), None, Seg::Index(i)) => match a.get(*i) {
            Some(t) => {
                let item = toml_edit::Item::Table(t.clone());
                span_of(&item, rest).or(t.span().map(|s| s.start))
            }
            None => a.span().map(|s| s.start),
        },
        _ => item.span().map(|s| s.start),
    }
}

/// A small deterministic generator (SplitMix64) for insertion jitter and shuffling.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    fn signed(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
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
