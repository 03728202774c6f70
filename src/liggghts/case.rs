//! A screening scene as a LIGGGHTS case directory: `in.screen`, one STL per part of the
//! apparatus, the particles' start as a data file, nothing else. Every number of the script
//! comes from the scene through the same functions the native engine uses (contact table, time
//! step, stroke, liquid reach), so the two engines run the same physics; the script's comments
//! say which paper quantity each block carries.
//!
//! The case runs from its own directory, wherever it is copied: `wetdem liggghts in.screen`,
//! `mpirun -np 2 wetdem liggghts in.screen`, and a dry case also in Debian's plain
//! `liggghts -in in.screen`.

use crate::apparatus::{Apparatus, Build, Part};
use crate::bridge::transfer::TransferLaw;
use crate::bridge::{CapillaryModel, RuptureCriterion};
use crate::dem::contact::RollingModel;
use crate::dem::engine::Particles;
use crate::dem::scene::Scene;
use crate::dem::start;
use crate::dem::Vec3;
use crate::output::write_atomic;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The input script's name inside a case directory.
pub const SCRIPT: &str = "in.screen";
/// The particles' start inside a case directory.
pub const START: &str = "start.data";
/// The dump of every sample (fraction retained, liquid on particles), one file of snapshots.
pub const SAMPLES: &str = "post/samples.liggghts";
/// Mesh dumps (wall liquid), one series per part: `post/walls/PART_STEP.vtk`.
pub const WALL_DUMPS: &str = "post/walls";
/// The fix ID of the liquid bridges; its per-atom columns `f_wet[1]` (liquid) and `f_wet[5]`
/// (bridge shares as if ruptured now) are what the post-processor adds up.
pub const FIX_ID: &str = "wet";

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
}

impl Schedule {
    pub fn of(scene: &Scene) -> Schedule {
        let s = &scene.file;
        let dt = scene.time_step();
        Schedule {
            dt,
            total_steps: (s.run.duration / dt).ceil() as u64,
            release_step: (s.run.release / dt).ceil() as u64,
            sample_every: ((s.output.sample_interval / dt).round() as u64).max(1),
            dump_every: (s.output.dump_interval > 0.0)
                .then(|| ((s.output.dump_interval / dt).round() as u64).max(1)),
        }
    }
}

/// The case of `scene`, ready to be written.
pub struct Case {
    pub script: String,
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

impl Case {
    pub fn of(scene: &Scene) -> Result<Case, CaseError> {
        check(scene)?;
        let start = scene
            .start_particles()
            .map_err(|e| refuse("particles.start", e.to_string()))?;
        let bounds = domain(scene, &start);
        let s = &scene.file;
        let schedule = Schedule::of(scene);
        let Schedule {
            dt,
            total_steps,
            release_step,
            sample_every,
            dump_every,
        } = schedule;
        let types = scene.particle_types();
        let n = types.len();
        let wall_type = n + 1;
        let table = scene.contact_table();
        let wall = scene.wall_material();
        let materials = scene.material_list();
        let geometry: &Apparatus = &s.apparatus.geometry;
        let moist = scene.is_moist();
        let mut o = String::new();
        let title = s.title.as_deref().unwrap_or("untitled scene");
        let names: Vec<&str> = types.iter().map(|t| t.name.as_str()).collect();

        // Writing into a String cannot fail.
        macro_rules! line { ($($t:tt)*) => { writeln!(o, $($t)*).expect("writing to a String") } }
        line!("# Batch screening in LIGGGHTS: {title}");
        line!(
            "# Written by wetdem from {} (wetdem screen --engine liggghts --write-case DIR).",
            scene.name
        );
        line!("# Run it from this directory: wetdem liggghts {SCRIPT}  (or mpirun -np 2 wetdem liggghts {SCRIPT}){}",
            if moist { "" } else { ";\n# a dry case also runs in Debian's plain LIGGGHTS: liggghts -in in.screen" });
        line!("# SI units. Atom types 1-{n} are the size classes ({}), type {wall_type} the walls ({}).", names.join(", "), materials[wall].name);
        line!("# Outputs: {SAMPLES} every sample (wetdem post reads it), dump/ every dump interval, {WALL_DUMPS}/ the walls.");
        line!();
        line!("shell mkdir dump post {WALL_DUMPS}");
        line!("units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes");
        line!();
        line!("# The charge at t = 0 (positions and velocities; masses as density x volume).");
        line!("read_data {START}");
        // LIGGGHTS bins the whole box at half the cutoff by default and clears every bin at each
        // build; the box is mostly empty room (ROOM), and bins one cutoff wide (2 r_max + skin)
        // made the built-in case 1.3x to 1.6x faster, dry and wet (validation/performance.md).
        let r_max = start.radius.iter().copied().fold(0.0, f64::max);
        line!(
            "neighbor {:e} bin\nneigh_modify delay 0 binsize {:e}",
            s.run.skin,
            2.0 * r_max + s.run.skin
        );
        line!();
        line!("# Contact coefficients per type pair (the paper's Table 3 through wetdem's translation:");
        line!("# restitution e -> gamman_abs = sqrt(4 meff kn ln^2 e / (ln^2 e + pi^2)), rolling arm ->");
        line!(
            "# coefficientRollingFriction = arm / R_eff); the wall type's own row is never used."
        );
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
                "fix m{} all property/global {name} peratomtypepair {m} {}",
                k + 1,
                matrix(value)
            );
        }
        let rolling = match table.rolling {
            RollingModel::Off => String::new(),
            RollingModel::Cdt => " rolling_friction cdt".into(),
            RollingModel::Epsd2 => " rolling_friction epsd2".into(),
        };
        let damping = if s.contact.tangential_damping {
            ""
        } else {
            " tangential_damping off"
        };
        let model = format!("model hooke/stiffness tangential history{rolling}");
        line!();
        line!("pair_style gran {model} absolute_damping on{damping}\npair_coeff * *");
        line!("timestep {dt:e}");
        line!();
        line!("# The apparatus (200 mm sieve; wires as {}-sided prisms), one mesh per part; a wire's facets", geometry.wire_facets);
        line!("# are long and thin, below LIGGGHTS's default angle check (curvature_tolerant).");
        let parts: Vec<&str> = Part::ALL.iter().map(|p| p.name()).collect();
        for part in &parts {
            line!("fix {part} all mesh/surface file stl/{part}.stl type {wall_type} curvature_tolerant yes");
        }
        let walls_fix = |parts: &[&str]| {
            format!(
                "fix walls all wall/gran {model} mesh n_meshes {} meshes {} absolute_damping on{damping}",
                parts.len(),
                parts.join(" ")
            )
        };
        line!("{}", walls_fix(&parts));
        line!();
        let motion = scene.motion();
        let period = 1.0 / motion.frequency;
        line!("# The stroke d_k(t) = A_k [sin(2 pi f t + phi_k) - sin phi_k] (f = {} Hz) of everything but the", motion.frequency);
        line!("# collecting bin, one viblin per axis; viblin's velocity -A w sin(w t + p) is the stroke's with p = phi - pi/2.");
        line!("# (LIGGGHTS 3.8 miscounts viblin's arguments and warns of excess ones: there are none.)");
        for part in Part::ALL.iter().filter(|p| **p != Part::CollectingBin) {
            for (k, axis) in ["1 0 0", "0 1 0", "0 0 1"].iter().enumerate() {
                if motion.amplitude[k] != 0.0 {
                    line!(
                        "fix move_{}_{} all move/mesh mesh {} viblin axis {axis} order 1 amplitude {:e} phase {:e} period {period:e}",
                        part.name(), ["x", "y", "z"][k], part.name(), motion.amplitude[k],
                        motion.phase[k] - std::f64::consts::FRAC_PI_2
                    );
                }
            }
        }
        line!();
        let g = Vec3::from(s.run.gravity);
        if g.norm() > 0.0 {
            let d = g / g.norm();
            line!(
                "fix gravity all gravity {:e} vector {:e} {:e} {:e}",
                g.norm(),
                d.x,
                d.y,
                d.z
            );
        }
        line!("fix integrate all nve/sphere");
        let mut columns = vec![
            "id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass",
        ];
        let mut sample_columns = vec!["id", "type", "x", "y", "z", "radius", "mass"];
        if moist {
            let l = s
                .liquid
                .as_ref()
                .expect("checked: a moist scene has [liquid]");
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
            let angles: Vec<f64> = types
                .iter()
                .map(|t| materials[t.material].contact_angle.to_degrees())
                .chain([materials[wall].contact_angle.to_degrees()])
                .collect();
            line!();
            line!("# Liquid bridges (wetdem's fix): {} % of the particles' mass as water, one film thickness on", scene.moisture_percent());
            line!("# every particle, dry walls; bridges with the closest element of every part (the screen's");
            line!("# elements are wires of radius {:e} m); reach = the largest rupture gap over the smallest radius.", 0.5 * geometry.wire_diameter);
            // The exact law and the exact rupture tabulate the bridges of the particles' radii.
            let exact = l.capillary == CapillaryModel::YoungLaplace
                || l.rupture == RuptureCriterion::YoungLaplace;
            let mut tables = if exact {
                format!(" &\n    radii {}", list(types.iter().map(|t| t.radius)))
            } else {
                String::new()
            };
            if l.transfer != TransferLaw::Parabola {
                tables += &format!(" &\n    transfer {}", l.transfer);
            }
            line!(
                "fix {FIX_ID} all liquidbridge capillary {} viscous {} {} viscosity {:e} min_gap_factor 0.001 &\n    \
                 surface_tension {:e} contact_angle {} rupture {} dynamic_rupture {} formation {} &\n    \
                 liquid_content {:e} liquid_density {:e} transfer_points {} reach {} &\n    \
                 walls {} wall_contact_angle {:e} wire_radius {}{tables}",
                l.capillary, l.viscous_normal, l.viscous_tangential, l.viscosity, l.surface_tension,
                list(angles.iter().copied()), l.rupture, if l.dynamic_rupture { "yes" } else { "no" }, l.formation,
                scene.moisture_percent(), l.density, l.transfer_points, reach_factor(scene, &start)?,
                parts.join(" "), materials[wall].contact_angle.to_degrees(), list(radii)
            );
            columns.extend(["f_wet[1]", "f_wet[5]"]);
            sample_columns.extend(["f_wet[1]", "f_wet[5]"]);
        }
        columns.extend(["omegax", "omegay", "omegaz"]);
        line!();
        line!("# Outputs: every sample (fraction retained, liquid), every dump interval (particles, walls).");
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
            "dump samples all custom {sample_every} {SAMPLES} {}",
            sample_columns.join(" ")
        );
        line!(
            "dump_modify samples sort id format \"{}\"",
            format(&sample_columns)
        );
        if let Some(every) = dump_every {
            line!(
                "dump particles all custom {every} dump/particles_*.liggghts {}",
                columns.join(" ")
            );
            line!(
                "dump_modify particles sort id format \"{}\"",
                format(&columns)
            );
            let cell = if moist {
                "id liquid_volume liquid_film"
            } else {
                "id"
            };
            for part in &parts {
                line!(
                    "dump wall_{part} all mesh/vtk {every} {WALL_DUMPS}/{part}_*.vtk {cell} {part}"
                );
            }
        }
        if moist {
            line!("thermo_style custom step atoms ke f_{FIX_ID}[1] f_{FIX_ID}[2] f_{FIX_ID}[3] f_{FIX_ID}[4] f_{FIX_ID}[5] f_{FIX_ID}[6] f_{FIX_ID}[7]");
            line!("thermo_modify format float %.10g");
        } else {
            line!("thermo_style custom step atoms ke");
        }
        line!("thermo {sample_every}");
        line!();
        line!("# The charge rests in the feed bin; its plate is pulled out at t = {} s (step {release_step}).", s.run.release);
        line!("run {release_step}");
        let remaining: Vec<&str> = parts
            .iter()
            .copied()
            .filter(|p| *p != Part::FeedPlate.name())
            .collect();
        let plate = Part::FeedPlate.name();
        line!("unfix walls");
        if dump_every.is_some() {
            line!("undump wall_{plate}");
        }
        for k in ["z", "y", "x"] {
            if motion.amplitude[["x", "y", "z"]
                .iter()
                .position(|a| *a == k)
                .expect("an axis")]
                != 0.0
            {
                line!("unfix move_{plate}_{k}");
            }
        }
        line!("unfix {plate}");
        line!("{}", walls_fix(&remaining));
        line!();
        let bin = geometry.bin_top();
        line!("# Screening: particles whose centre falls below the collecting bin's rim (z < {bin:e} m) have passed;");
        line!("# they leave the run after every sample (native wetdem removes them at once; both count them from");
        line!("# the moment they cross the rim).");
        line!("region bin block INF INF INF INF INF {bin:e} units box");
        let (lo, hi) = bounds;
        let escape = (hi.x - lo.x).min(hi.y - lo.y) / 2.0 - ESCAPE_MARGIN;
        line!("# Spheres thrown over the frame far beyond the apparatus leave too (r > {escape:e} m from the axis), before");
        line!("# they reach the box's faces, where LIGGGHTS would drop them and their liquid with them (native");
        line!("# wetdem counts them once they fall below the rim).");
        line!("region escaped cylinder z 0 0 {escape:e} INF INF side out units box");
        line!("region gone union 2 bin escaped");
        let first = release_step / sample_every + 1;
        let last = total_steps / sample_every;
        if first <= last {
            line!("variable sample loop {first} {last}");
            line!("label screening");
            line!("variable upto equal ${{sample}}*{sample_every}");
            line!("run ${{upto}} upto");
            line!("delete_atoms region gone compress no");
            line!("next sample");
            line!("jump SELF screening");
        }
        if total_steps % sample_every != 0 || first > last {
            line!("run {total_steps} upto");
        }
        Ok(Case {
            script: o,
            schedule,
            scene: scene.clone(),
            start,
            bounds,
        })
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
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp: PathBuf = dir.with_file_name(format!(".partial-{}-{name}", std::process::id()));
        let result = (|| {
            let _ = std::fs::remove_dir_all(&tmp);
            std::fs::create_dir_all(&tmp)?;
            write_atomic(&tmp.join(SCRIPT), |w| w.write_all(self.script.as_bytes()))?;
            self.scene
                .file
                .apparatus
                .geometry
                .write_stl(&tmp.join("stl"))?;
            let types = self.scene.particle_types().len() + 1;
            let title = self.scene.file.title.as_deref().unwrap_or("wetdem scene");
            start::write(&tmp.join(START), title, &self.start, types, self.bounds)?;
            if dir.exists() {
                std::fs::remove_dir_all(dir)?;
            }
            std::fs::rename(&tmp, dir)
        })();
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&tmp);
        }
        result.map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", dir.display())))
    }
}
