//! What a scene file holds, as serde reads it: one struct per TOML table, the defaults beside
//! their fields.

use crate::apparatus::Apparatus;
use crate::contact::RollingModel;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use wetdem_core::liquid::LiquidSettings;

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
    pub liquid: Option<LiquidSettings>,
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
    /// Rolling-resistance arm \[m\].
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
    /// Mass per sphere \[kg\]; without it, the material's density times the nominal volume.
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
    /// Per axis \[m\].
    pub amplitude: [f64; 3],
    #[serde(default)]
    pub phase_deg: [f64; 3],
    #[serde(default)]
    pub start: f64,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated time \[s\].
    pub duration: f64,
    /// When the feed bin's plate is pulled out \[s\].
    pub release: f64,
    /// Time step \[s\]; without it, the shortest contact time divided by `steps_per_contact`.
    pub dt: Option<f64>,
    #[serde(default = "twenty")]
    pub steps_per_contact: f64,
    /// Verlet skin \[m\].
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
    /// Interval between dumps \[s\]; 0 for none.
    pub dump_interval: f64,
    /// Interval between samples of the fraction retained and liquid distribution \[s\].
    pub sample_interval: f64,
    /// LIGGGHTS cases: simulated time between two restart files after the release \[s\], rounded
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
