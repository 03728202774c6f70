//! A screening scene as a LIGGGHTS case directory: `in.screen`, one STL per part of the
//! apparatus, the particles' start as a data file, nothing else. Every number of the script
//! comes from the scene through the same functions the native engine uses (contact table, time
//! step, stroke, liquid reach), so the two engines run the same physics; the script's comments
//! say which paper quantity each block carries.
//!
//! The case runs from its own directory, wherever it is copied: `wetdem liggghts in.screen`,
//! `mpirun -np 2 wetdem liggghts in.screen`, and a dry case also in Debian's plain
//! `liggghts -in in.screen`.

use crate::apparatus::{Build, Part};
use crate::bridge::transfer::TransferLaw;
use crate::bridge::{CapillaryModel, RuptureCriterion};
use crate::dem::contact::RollingModel;
use crate::dem::engine::Particles;
use crate::dem::scene::Scene;
use crate::dem::start;
use crate::dem::Vec3;
use crate::output::{write_atomic, write_dir_atomic};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The input script's name inside a case directory.
pub const SCRIPT: &str = "in.screen";
/// The particles' start inside a case directory.
pub const START: &str = "start.data";
/// The dumps of the samples (fraction retained, liquid on particles), one file per sample:
/// `post/samples/samples_STEP.liggghts`.
pub const SAMPLES: &str = "post/samples";
/// A sample's file in [`SAMPLES`], `*` its step.
const SAMPLE_FILES: &str = "samples_*.liggghts";
/// The script that continues a stopped case from its latest restart file.
pub const RESUME_SCRIPT: &str = "in.resume";
/// Where the restart files go.
pub const RESTART_DIR: &str = "restart";
/// The restart files, one per restart step; LIGGGHTS's `read_restart` of the pattern reads the
/// latest.
pub const RESTARTS: &str = "restart/screen.*.restart";
/// Mesh dumps (wall liquid), one series per part: `post/walls/PART_STEP.vtk`.
pub const WALL_DUMPS: &str = "post/walls";
/// The fix ID of the liquid bridges; its per-atom columns `f_wet[1]` (liquid) and `f_wet[5]`
/// (bridge shares as if ruptured now) are what the post-processor adds up.
pub const FIX_ID: &str = "wet";
/// The IDs of the fixes that declare atom type 1 (see `Blocks::smallest_type`).
const SMALLEST_TEMPLATE: &str = "smallest_class";
const SMALLEST_DECLARED: &str = "types_from_1";

/// Why a scene cannot become a LIGGGHTS case, with the scene field at fault.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseError {
    pub field: String,
    pub message: String,
}

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "field `{}`: {} (LIGGGHTS case)",
            self.field, self.message
        )
    }
}

impl std::error::Error for CaseError {}

fn refuse(field: &str, message: impl Into<String>) -> CaseError {
    CaseError {
        field: field.into(),
        message: message.into(),
    }
}

/// Steps and output intervals of a case, as both engines count them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    pub dt: f64,
    pub total_steps: u64,
    /// The first step without the feed bin's plate (the native engine's `t >= release`).
    pub release_step: u64,
    pub sample_every: u64,
    pub dump_every: Option<u64>,
    /// LIGGGHTS cases: the steps between two restart files after the release, a whole number
    /// of samples.
    pub restart_every: Option<u64>,
}

impl Schedule {
    pub fn of(scene: &Scene) -> Schedule {
        let s = &scene.file;
        let dt = scene.time_step();
        let sample_every = ((s.output.sample_interval / dt).round() as u64).max(1);
        Schedule {
            dt,
            total_steps: (s.run.duration / dt).ceil() as u64,
            release_step: (s.run.release / dt).ceil() as u64,
            sample_every,
            dump_every: (s.output.dump_interval > 0.0)
                .then(|| ((s.output.dump_interval / dt).round() as u64).max(1)),
            restart_every: (s.output.restart_interval > 0.0).then(|| {
                let samples = (s.output.restart_interval / s.output.sample_interval).round();
                sample_every * (samples as u64).max(1)
            }),
        }
    }
}

/// The case of `scene`, ready to be written.
pub struct Case {
    pub script: String,
    /// [`RESUME_SCRIPT`], when the case writes restart files.
    pub resume: Option<String>,
    pub schedule: Schedule,
    scene: Scene,
    start: Particles,
    /// The simulation box.
    bounds: (Vec3, Vec3),
}

/// The fix's reach as LIGGGHTS wants it, a multiple of r_i + r_j: the liquid's largest rupture
/// gap (the bound the native engine's neighbour lists use) over the smallest radius, which
/// covers particle pairs ((f - 1)(r_i + r_j)) and walls (about (f - 1) r_i) alike.
fn reach_factor(scene: &Scene, particles: &Particles) -> Result<f64, CaseError> {
    let geometry = &scene.file.apparatus.geometry;
    let walls = geometry.walls(&build(scene));
    let wet = scene
        .wet_state(particles, &walls)
        .map_err(|e| refuse("liquid", e.to_string()))?;
    let r_min = particles
        .radius
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    // Two decimals, rounded up: the script stays readable and the bound holds.
    Ok(((1.0 + wet.reach(&particles.radius) / r_min) * 100.0).ceil() / 100.0)
}

fn build(scene: &Scene) -> Build {
    Build {
        natural: false,
        wall_material: scene.wall_material(),
        motion: scene.motion(),
        release_at: scene.file.run.release,
    }
}

/// Room beside and above the apparatus [m]: spheres thrown off the screen over the frame (at up
/// to about 2 m/s in the built-in scene) or off the impact plate fall below the collecting bin's
/// rim, and leave the run there, long before they would reach the box's faces.
const ROOM: f64 = 0.3;

/// Room kept between a sphere that has flown out of reach and the box's side: more than such a
/// sphere (at about 2 m/s) travels in a sample interval.
const ESCAPE_MARGIN: f64 = 0.05;

/// The simulation box: the apparatus in its triangle form, widened by the stroke, with room at
/// the sides, and every particle. LIGGGHTS 3.8 silently drops an atom leaving it, and its
/// liquid with it (the fix's ledger, f_wet[6] against f_wet[7], then shows the loss; `thermo_modify
/// lost error` misfires after `delete_atoms` in 3.8).
fn domain(scene: &Scene, particles: &Particles) -> (Vec3, Vec3) {
    let walls = scene.file.apparatus.geometry.walls(&build(scene));
    let (mut lo, mut hi) = walls.extent().expect("the apparatus has walls");
    let margin = scene.motion().reach() + 0.01;
    lo -= Vec3::new(ROOM, ROOM, margin);
    hi += Vec3::new(ROOM, ROOM, ROOM);
    for (x, r) in particles.x.iter().zip(&particles.radius) {
        lo = lo.inf(&(x - Vec3::repeat(2.0 * r)));
        hi = hi.sup(&(x + Vec3::repeat(2.0 * r)));
    }
    (lo, hi)
}

fn list(values: impl IntoIterator<Item = f64>) -> String {
    values
        .into_iter()
        .map(|v| format!("{v:e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// What LIGGGHTS cannot run of a scene, before anything is written.
fn check(scene: &Scene) -> Result<(), CaseError> {
    let s = &scene.file;
    if s.motion.start != 0.0 {
        return Err(refuse(
            "motion.start",
            "the case writer starts the stroke at t = 0; a delayed start is not written yet",
        ));
    }
    if !(s.run.release > 0.0 && s.run.release < s.run.duration) {
        return Err(refuse(
            "run.release",
            format!(
                "the plate's release must fall inside the run (0, {}) s, got {}",
                s.run.duration, s.run.release
            ),
        ));
    }
    if s.particles.class.iter().any(|c| c.material.is_some()) {
        return Err(refuse(
            "particles.class.material",
            "one material per charge: the fix takes one contact angle per atom type, and so does this writer",
        ));
    }
    Ok(())
}

/// Writing into a String cannot fail.
macro_rules! line {
    ($o:expr) => { writeln!($o).expect("writing to a String") };
    ($o:expr, $($t:tt)*) => { writeln!($o, $($t)*).expect("writing to a String") };
}

/// How a script gets its atoms: the charge at t = 0, or the latest restart file.
#[derive(Clone, Copy, PartialEq)]
enum Origin {
    Start,
    Restart,
}

/// The blocks of the two scripts, from one scene: `in.screen` runs the case from t = 0,
/// `in.resume` continues it from its latest restart file, after the release (the only time
/// restarts are written). What both declare, they declare with the same IDs, so that LIGGGHTS
/// gives every fix its restart data back.
struct Blocks<'a> {
    scene: &'a Scene,
    start: &'a Particles,
    bounds: (Vec3, Vec3),
    schedule: Schedule,
    types: Vec<crate::dem::material::ParticleType>,
    materials: Vec<crate::dem::material::Material>,
    wall: usize,
    /// The contact model, as both `pair_style gran` and `wall/gran` take it.
    model: String,
    damping: &'static str,
}

impl<'a> Blocks<'a> {
    fn new(scene: &'a Scene, start: &'a Particles, bounds: (Vec3, Vec3)) -> Blocks<'a> {
        let s = &scene.file;
        let rolling = match scene.contact_table().rolling {
            RollingModel::Off => "",
            RollingModel::Cdt => " rolling_friction cdt",
            RollingModel::Epsd2 => " rolling_friction epsd2",
        };
        Blocks {
            scene,
            start,
            bounds,
            schedule: Schedule::of(scene),
            types: scene.particle_types(),
            materials: scene.material_list(),
            wall: scene.wall_material(),
            model: format!("model hooke/stiffness tangential history{rolling}"),
            damping: if s.contact.tangential_damping {
                ""
            } else {
                " tangential_damping off"
            },
        }
    }

    /// The parts present before the release, or after it (without the feed bin's plate).
    fn parts(origin: Origin) -> Vec<&'static str> {
        Part::ALL
            .iter()
            .filter(|p| origin == Origin::Start || **p != Part::FeedPlate)
            .map(|p| p.name())
            .collect()
    }

    fn script(&self, origin: Origin) -> Result<String, CaseError> {
        let mut o = String::new();
        self.header(&mut o, origin);
        self.atoms(&mut o, origin);
        self.contacts(&mut o);
        let parts = Blocks::parts(origin);
        self.apparatus(&mut o, &parts);
        self.stroke(&mut o, &parts);
        self.forces(&mut o);
        if self.scene.is_moist() {
            self.liquid(&mut o)?;
        }
        if origin == Origin::Restart {
            let plate = Part::FeedPlate.name();
            line!(o, "# The fix numbers its walls' liquid as listed, the plate's too; once it has found them,");
            line!(o, "# the plate goes again, as at the release.");
            line!(o, "unfix {plate}");
        }
        self.outputs(&mut o, &parts);
        if origin == Origin::Start {
            self.release(&mut o);
        }
        self.screening(&mut o, origin);
        Ok(o)
    }

    fn header(&self, o: &mut String, origin: Origin) {
        let s = &self.scene.file;
        let title = s.title.as_deref().unwrap_or("untitled scene");
        let n = self.types.len();
        let names: Vec<&str> = self.types.iter().map(|t| t.name.as_str()).collect();
        let moist = self.scene.is_moist();
        line!(o, "# Batch screening in LIGGGHTS: {title}");
        line!(
            o,
            "# Written by wetdem from {} (wetdem screen --engine liggghts --write-case DIR).",
            self.scene.name
        );
        match origin {
            Origin::Start => {
                line!(o, "# Run it from this directory: wetdem liggghts {SCRIPT}  (or mpirun -np 2 wetdem liggghts {SCRIPT}){}",
                    if moist { "" } else { ";\n# a dry case also runs in Debian's plain LIGGGHTS: liggghts -in in.screen" });
                if self.schedule.restart_every.is_some() {
                    line!(o, "# After the release it writes a restart file every {} s; {RESUME_SCRIPT} continues a", s.output.restart_interval);
                    line!(o, "# stopped run from the latest one.");
                }
            }
            Origin::Restart => {
                line!(o, "# Continues {SCRIPT} from its latest restart file ({RESTARTS}, written after the release):");
                line!(o, "# wetdem liggghts {RESUME_SCRIPT}  (or under mpirun, on any number of ranks). The outputs of the");
                line!(
                    o,
                    "# steps it runs again replace the stopped run's, file by file."
                );
            }
        }
        line!(
            o,
            "# SI units. Atom types 1-{n} are the size classes ({}), type {} the walls ({}).",
            names.join(", "),
            n + 1,
            self.materials[self.wall].name
        );
        line!(o, "# Outputs: {SAMPLES}/ every sample (wetdem post reads it), dump/ every dump interval, {WALL_DUMPS}/ the walls.");
        line!(o);
    }

    fn atoms(&self, o: &mut String, origin: Origin) {
        line!(
            o,
            "shell mkdir dump post {SAMPLES} {WALL_DUMPS} {RESTART_DIR}"
        );
        line!(
            o,
            "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off"
        );
        // LIGGGHTS would cut the box across its longest side, the height: the charge, the bed
        // and the screen each lie at one height, so one rank would hold every sphere.
        line!(o, "# MPI ranks share the box across the sieve, not along its height, where the spheres are.");
        line!(o, "processors * * 1");
        line!(o);
        match origin {
            Origin::Start => {
                line!(
                    o,
                    "# The charge at t = 0 (positions and velocities; masses as density x volume)."
                );
                line!(o, "read_data {START}");
            }
            Origin::Restart => {
                line!(o, "# The latest restart: atoms with their contact histories and liquid, the meshes where the");
                line!(o, "# stroke had moved them, the fixes' state (read back by the IDs declared below).");
                line!(o, "read_restart {RESTARTS}");
            }
        }
        self.smallest_type(o);
        line!(o, "communicate single vel yes");
        // LIGGGHTS bins the whole box at half the cutoff by default and clears every bin at each
        // build; the box is mostly empty room (ROOM), and bins one cutoff wide (2 r_max + skin)
        // made the built-in case 1.3x to 1.6x faster, dry and wet (validation/performance.md).
        let r_max = self.start.radius.iter().copied().fold(0.0, f64::max);
        let skin = self.scene.file.run.skin;
        line!(
            o,
            "neighbor {skin:e} bin\nneigh_modify delay 0 binsize {:e}",
            2.0 * r_max + skin
        );
        line!(o);
    }

    /// LIGGGHTS refuses every `run` whose smallest atom type in use, over the atoms and the
    /// fixes that declare types, is not 1: once the whole smallest class has passed and left,
    /// only a declaration keeps type 1 in use. A template is not inserted by itself; the
    /// distribution over it is what declares the type.
    fn smallest_type(&self, o: &mut String) {
        let smallest = &self.types[0];
        let density = start::density(smallest.mass, smallest.radius);
        line!(o, "# Type 1 ({}) declared, never inserted: LIGGGHTS stops a run whose smallest type in use is not 1,", smallest.name);
        line!(o, "# as when the whole class has passed and left.");
        line!(
            o,
            "fix {SMALLEST_TEMPLATE} all particletemplate/sphere 15485863 atom_type 1 density constant {density:e} radius constant {:e}",
            smallest.radius
        );
        line!(
            o,
            "fix {SMALLEST_DECLARED} all particledistribution/discrete 32452843 1 {SMALLEST_TEMPLATE} 1.0"
        );
    }

    fn contacts(&self, o: &mut String) {
        line!(o, "# Contact coefficients per type pair (the paper's Table 3 through wetdem's translation:");
        line!(o, "# restitution e -> gamman_abs = sqrt(4 meff kn ln^2 e / (ln^2 e + pi^2)), rolling arm ->");
        line!(
            o,
            "# coefficientRollingFriction = arm / R_eff); the wall type's own row is never used."
        );
        let table = self.scene.contact_table();
        let (n, wall) = (self.types.len(), self.wall);
        let pair = |i: usize, j: usize| match (i < n, j < n) {
            (true, true) => table.pair(i, j),
            (true, false) => table.wall(i, wall),
            (false, true) => table.wall(j, wall),
            (false, false) => table.wall(0, wall),
        };
        let m = n + 1;
        let matrix = |f: &dyn Fn(&crate::dem::contact::PairParams) -> f64| {
            list(
                (0..m)
                    .flat_map(|i| (0..m).map(move |j| (i, j)))
                    .map(|(i, j)| f(pair(i, j))),
            )
        };
        type Coefficient = fn(&crate::dem::contact::PairParams) -> f64;
        let coefficients: [(&str, Coefficient); 6] = [
            ("kn", |p| p.kn),
            ("kt", |p| p.kt),
            ("gamman_abs", |p| p.gamma_n),
            ("gammat_abs", |p| p.gamma_t),
            ("coefficientFriction", |p| p.friction),
            ("coefficientRollingFriction", |p| p.rolling),
        ];
        for (k, (name, value)) in coefficients.iter().enumerate() {
            line!(
                o,
                "fix m{} all property/global {name} peratomtypepair {m} {}",
                k + 1,
                matrix(value)
            );
        }
        line!(o);
        line!(
            o,
            "pair_style gran {} absolute_damping on{}\npair_coeff * *",
            self.model,
            self.damping
        );
        line!(o, "timestep {:e}", self.schedule.dt);
        line!(o);
    }

    fn walls_fix(&self, parts: &[&str]) -> String {
        format!(
            "fix walls all wall/gran {} mesh n_meshes {} meshes {} absolute_damping on{}",
            self.model,
            parts.len(),
            parts.join(" "),
            self.damping
        )
    }

    /// Every part's mesh (after a restart, where the stroke had moved it), and the wall contacts
    /// of `parts`.
    fn apparatus(&self, o: &mut String, parts: &[&str]) {
        let geometry = &self.scene.file.apparatus.geometry;
        line!(o, "# The apparatus (200 mm sieve; wires as {}-sided prisms), one mesh per part; a wire's facets", geometry.wire_facets);
        line!(
            o,
            "# are long and thin, below LIGGGHTS's default angle check (curvature_tolerant)."
        );
        for part in Part::ALL.iter().map(|p| p.name()) {
            line!(
                o,
                "fix {part} all mesh/surface file stl/{part}.stl type {} curvature_tolerant yes",
                self.types.len() + 1
            );
        }
        line!(o, "{}", self.walls_fix(parts));
        line!(o);
    }

    /// The stroke's `fix move/mesh` of each moving part and axis, as (fix ID, part, axis index).
    fn movers(&self, parts: &[&'static str]) -> Vec<(String, &'static str, usize)> {
        let motion = self.scene.motion();
        let collecting = Part::CollectingBin.name();
        parts
            .iter()
            .filter(|p| **p != collecting)
            .flat_map(|&part| {
                (0..3)
                    .filter(|&k| motion.amplitude[k] != 0.0)
                    .map(move |k| (format!("move_{part}_{}", ["x", "y", "z"][k]), part, k))
            })
            .collect()
    }

    fn stroke(&self, o: &mut String, parts: &[&'static str]) {
        let motion = self.scene.motion();
        let period = 1.0 / motion.frequency;
        line!(o, "# The stroke d_k(t) = A_k [sin(2 pi f t + phi_k) - sin phi_k] (f = {} Hz) of everything but the", motion.frequency);
        line!(o, "# collecting bin, one viblin per axis; viblin's velocity -A w sin(w t + p) is the stroke's with p = phi - pi/2.");
        line!(o, "# (LIGGGHTS 3.8 miscounts viblin's arguments and warns of excess ones: there are none.)");
        for (id, part, k) in self.movers(parts) {
            let axis = ["1 0 0", "0 1 0", "0 0 1"][k];
            line!(
                o,
                "fix {id} all move/mesh mesh {part} viblin axis {axis} order 1 amplitude {:e} phase {:e} period {period:e}",
                motion.amplitude[k],
                motion.phase[k] - std::f64::consts::FRAC_PI_2
            );
        }
        line!(o);
    }

    fn forces(&self, o: &mut String) {
        let g = Vec3::from(self.scene.file.run.gravity);
        if g.norm() > 0.0 {
            let d = g / g.norm();
            line!(
                o,
                "fix gravity all gravity {:e} vector {:e} {:e} {:e}",
                g.norm(),
                d.x,
                d.y,
                d.z
            );
        }
        line!(o, "fix integrate all nve/sphere");
    }

    fn liquid(&self, o: &mut String) -> Result<(), CaseError> {
        let scene = self.scene;
        let l = scene
            .file
            .liquid
            .as_ref()
            .expect("checked: a moist scene has [liquid]");
        let geometry = &scene.file.apparatus.geometry;
        let radii: Vec<f64> = Part::ALL
            .iter()
            .map(|&p| {
                if p == Part::Screen {
                    0.5 * geometry.wire_diameter
                } else {
                    0.0
                }
            })
            .collect();
        let wall_angle = self.materials[self.wall].contact_angle.to_degrees();
        let angles: Vec<f64> = self
            .types
            .iter()
            .map(|t| self.materials[t.material].contact_angle.to_degrees())
            .chain([wall_angle])
            .collect();
        line!(o);
        line!(o, "# Liquid bridges (wetdem's fix): {} % of the particles' mass as water, one film thickness on", scene.moisture_percent());
        line!(o, "# every particle, dry walls; bridges with the closest element of every part (the screen's");
        line!(o, "# elements are wires of radius {:e} m); reach = the largest rupture gap over the smallest radius.", 0.5 * geometry.wire_diameter);
        // The exact law and the exact rupture tabulate the bridges of the particles' radii.
        let exact = l.capillary == CapillaryModel::YoungLaplace
            || l.rupture == RuptureCriterion::YoungLaplace;
        let mut tables = if exact {
            format!(
                " &\n    radii {}",
                list(self.types.iter().map(|t| t.radius))
            )
        } else {
            String::new()
        };
        if l.transfer != TransferLaw::Parabola {
            tables += &format!(" &\n    transfer {}", l.transfer);
        }
        // Every part, the feed bin's plate too, in both scripts: the restart data numbers the
        // walls' liquid in this order.
        let all: Vec<&str> = Part::ALL.iter().map(|p| p.name()).collect();
        line!(
            o,
            "fix {FIX_ID} all liquidbridge capillary {} viscous {} {} viscosity {:e} min_gap_factor {:e} &\n    \
             surface_tension {:e} contact_angle {} rupture {} dynamic_rupture {} formation {} &\n    \
             liquid_content {:e} liquid_density {:e} transfer_points {} reach {} &\n    \
             walls {} wall_contact_angle {wall_angle:e} wire_radius {}{tables}",
            l.capillary, l.viscous_normal, l.viscous_tangential, l.viscosity, l.min_gap_factor, l.surface_tension,
            list(angles.iter().copied()), l.rupture, if l.dynamic_rupture { "yes" } else { "no" }, l.formation,
            scene.moisture_percent(), l.density, l.transfer_points, reach_factor(scene, self.start)?,
            all.join(" "), list(radii)
        );
        Ok(())
    }

    fn outputs(&self, o: &mut String, parts: &[&str]) {
        let Schedule {
            sample_every,
            dump_every,
            ..
        } = self.schedule;
        let moist = self.scene.is_moist();
        let mut columns = vec![
            "id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass",
        ];
        let mut sample_columns = vec!["id", "type", "x", "y", "z", "radius", "mass"];
        if moist {
            columns.extend(["f_wet[1]", "f_wet[5]"]);
            sample_columns.extend(["f_wet[1]", "f_wet[5]"]);
        }
        columns.extend(["omegax", "omegay", "omegaz"]);
        line!(o);
        line!(o, "# Outputs: every sample (fraction retained, liquid), every dump interval (particles, walls).");
        let format = |cols: &[&str]| {
            cols.iter()
                .map(|c| {
                    if *c == "id" || *c == "type" {
                        "%d"
                    } else {
                        "%.17g"
                    }
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        line!(
            o,
            "dump samples all custom {sample_every} {SAMPLES}/{SAMPLE_FILES} {}",
            sample_columns.join(" ")
        );
        line!(
            o,
            "dump_modify samples sort id format \"{}\"",
            format(&sample_columns)
        );
        if let Some(every) = dump_every {
            line!(
                o,
                "dump particles all custom {every} dump/particles_*.liggghts {}",
                columns.join(" ")
            );
            line!(
                o,
                "dump_modify particles sort id format \"{}\"",
                format(&columns)
            );
            let cell = if moist {
                "id liquid_volume liquid_film"
            } else {
                "id"
            };
            for part in parts {
                line!(
                    o,
                    "dump wall_{part} all mesh/vtk {every} {WALL_DUMPS}/{part}_*.vtk {cell} {part}"
                );
            }
        }
        if moist {
            line!(o, "thermo_style custom step atoms ke f_{FIX_ID}[1] f_{FIX_ID}[2] f_{FIX_ID}[3] f_{FIX_ID}[4] f_{FIX_ID}[5] f_{FIX_ID}[6] f_{FIX_ID}[7]");
            line!(o, "thermo_modify format float %.10g");
        } else {
            line!(o, "thermo_style custom step atoms ke");
        }
        line!(o, "thermo {sample_every}");
        line!(o);
    }

    fn release(&self, o: &mut String) {
        let release_step = self.schedule.release_step;
        line!(o, "# The charge rests in the feed bin; its plate is pulled out at t = {} s (step {release_step}).", self.scene.file.run.release);
        line!(o, "run {release_step}");
        let plate = Part::FeedPlate.name();
        line!(o, "unfix walls");
        if self.schedule.dump_every.is_some() {
            line!(o, "undump wall_{plate}");
        }
        // The plate's movers in the reverse order of their creation, as LIGGGHTS requires.
        for (id, _, _) in self.movers(&[plate]).iter().rev() {
            line!(o, "unfix {id}");
        }
        line!(o, "unfix {plate}");
        line!(o, "{}", self.walls_fix(&Blocks::parts(Origin::Restart)));
        line!(o);
    }

    fn screening(&self, o: &mut String, origin: Origin) {
        let geometry = &self.scene.file.apparatus.geometry;
        let Schedule {
            total_steps,
            release_step,
            sample_every,
            restart_every,
            ..
        } = self.schedule;
        let bin = geometry.bin_top();
        line!(o, "# Screening: particles whose centre falls below the collecting bin's rim (z < {bin:e} m) have passed;");
        line!(o, "# they leave the run after every sample (native wetdem removes them at once; both count them from");
        line!(o, "# the moment they cross the rim).");
        line!(o, "region bin block INF INF INF INF INF {bin:e} units box");
        let (lo, hi) = self.bounds;
        let escape = (hi.x - lo.x).min(hi.y - lo.y) / 2.0 - ESCAPE_MARGIN;
        line!(o, "# Spheres thrown over the frame far beyond the apparatus leave too (r > {escape:e} m from the axis), before");
        line!(o, "# they reach the box's faces, where LIGGGHTS would drop them and their liquid with them (native");
        line!(o, "# wetdem counts them once they fall below the rim).");
        line!(
            o,
            "region escaped cylinder z 0 0 {escape:e} INF INF side out units box"
        );
        line!(o, "region gone union 2 bin escaped");
        let last = total_steps / sample_every;
        let first = match origin {
            Origin::Start => (release_step / sample_every + 1).to_string(),
            Origin::Restart => {
                // Restarts fall on samples, written before that sample's passed spheres left;
                // LIGGGHTS deletes atoms after a restart only once a run has set them up.
                line!(o, "# The sample of the restart again (a run of no steps), then its passed spheres leave.");
                line!(o, "run 0");
                line!(o, "delete_atoms region gone compress no");
                line!(o, "variable restarted equal step/{sample_every}+1");
                "${restarted}".to_string()
            }
        };
        if let Some(every) = restart_every {
            line!(
                o,
                "# A restart file every {every} steps (on a sample), for {RESUME_SCRIPT}."
            );
            line!(o, "restart {every} {RESTARTS}");
        }
        if release_step / sample_every < last {
            line!(o, "variable sample loop {first} {last}");
            line!(o, "label screening");
            line!(o, "variable upto equal ${{sample}}*{sample_every}");
            line!(o, "run ${{upto}} upto");
            line!(o, "delete_atoms region gone compress no");
            line!(o, "next sample");
            line!(o, "jump SELF screening");
        }
        if total_steps % sample_every != 0 || release_step / sample_every >= last {
            line!(o, "run {total_steps} upto");
        }
    }
}

impl Case {
    pub fn of(scene: &Scene) -> Result<Case, CaseError> {
        check(scene)?;
        let start = scene
            .start_particles()
            .map_err(|e| refuse("particles.start", e.to_string()))?;
        let bounds = domain(scene, &start);
        let blocks = Blocks::new(scene, &start, bounds);
        let script = blocks.script(Origin::Start)?;
        let schedule = blocks.schedule;
        let resume = match schedule.restart_every {
            Some(_) => Some(blocks.script(Origin::Restart)?),
            None => None,
        };
        Ok(Case {
            script,
            resume,
            schedule,
            scene: scene.clone(),
            start,
            bounds,
        })
    }

    /// Where a stopped run of this very case in `dir` (its scripts as this case writes them)
    /// resumes: the latest restart file that a sample of a later step proves complete
    /// (LIGGGHTS writes a step's restart after its sample and before the next step, so a run
    /// killed while writing one leaves no later sample). Restart files after it are set aside
    /// (renamed, so that `read_restart` does not take them) and listed.
    pub fn resume_point(&self, dir: &Path) -> std::io::Result<Option<ResumePoint>> {
        let same = |name: &str, text: Option<&String>| {
            text.is_some_and(|t| std::fs::read_to_string(dir.join(name)).is_ok_and(|f| f == *t))
        };
        if !same(SCRIPT, Some(&self.script)) || !same(RESUME_SCRIPT, self.resume.as_ref()) {
            return Ok(None);
        }
        let (restart_dir, restart_files) = RESTARTS.rsplit_once('/').expect("a directory");
        let restarts = stepped_files(&dir.join(restart_dir), restart_files)?;
        let last_sample = stepped_files(&dir.join(SAMPLES), SAMPLE_FILES)?
            .iter()
            .map(|(step, _)| *step)
            .max();
        let Some(step) = restarts
            .iter()
            .map(|(step, _)| *step)
            .filter(|&step| last_sample.is_some_and(|last| last > step))
            .max()
        else {
            return Ok(None);
        };
        let mut set_aside = Vec::new();
        for (later, path) in restarts.into_iter().filter(|(s, _)| *s > step) {
            // LIGGGHTS's wildcard takes any name that starts as the pattern does.
            let name = path.file_name().expect("a file").to_string_lossy();
            let aside = path.with_file_name(format!("{UNPROVEN}.{name}"));
            std::fs::rename(&path, &aside)?;
            set_aside.push((later, aside));
        }
        Ok(Some(ResumePoint { step, set_aside }))
    }

    /// Writes the case into `dir` (created; an earlier case there is replaced). Everything goes
    /// into a sibling directory first and is renamed into place once complete.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        if dir.exists() && !dir.join(SCRIPT).is_file() {
            let empty = std::fs::read_dir(dir)?.next().is_none();
            if !empty {
                return Err(std::io::Error::other(format!(
                    "{}: not empty and not a LIGGGHTS case (no {SCRIPT}); choose another directory",
                    dir.display()
                )));
            }
        }
        write_dir_atomic(dir, |tmp| {
            write_atomic(&tmp.join(SCRIPT), |w| w.write_all(self.script.as_bytes()))?;
            if let Some(resume) = &self.resume {
                write_atomic(&tmp.join(RESUME_SCRIPT), |w| w.write_all(resume.as_bytes()))?;
            }
            self.scene
                .file
                .apparatus
                .geometry
                .write_stl(&tmp.join("stl"))?;
            let types = self.scene.particle_types().len() + 1;
            let title = self.scene.file.title.as_deref().unwrap_or("wetdem scene");
            start::write(&tmp.join(START), title, &self.start, types, self.bounds)
        })
    }
}

/// The restart a stopped case resumes from.
#[derive(Debug, PartialEq)]
pub struct ResumePoint {
    pub step: u64,
    /// Later restart files, maybe cut short, renamed out of `read_restart`'s way: (step, new path).
    pub set_aside: Vec<(u64, PathBuf)>,
}

/// The prefix of a restart file set aside by [`Case::resume_point`].
const UNPROVEN: &str = "unproven";

/// The files in `dir` named by `pattern` (one `*` for the step), with their steps; none when
/// `dir` does not exist.
fn stepped_files(dir: &Path, pattern: &str) -> std::io::Result<Vec<(u64, PathBuf)>> {
    let (prefix, suffix) = pattern.split_once('*').expect("a pattern");
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut files = Vec::new();
    for entry in entries {
        let path = entry?.path();
        let step = path.file_name().and_then(|n| n.to_str()).and_then(|n| {
            n.strip_prefix(prefix)?
                .strip_suffix(suffix)?
                .parse::<u64>()
                .ok()
        });
        if let Some(step) = step {
            files.push((step, path));
        }
    }
    Ok(files)
}
