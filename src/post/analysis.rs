//! What a screening study reports from dumps: the fraction retained Y(t) (the paper's eq. 44),
//! per size class (eq. 45), the liquid on particles above and in the collecting bin and on each
//! wall, and the characteristic numbers t50, t90 of the undersize and the final Y.
//!
//! Y(t) = m(t) / m(0), m = the mass of the particles and the liquid that are not in the
//! collecting bin: the particles above the bin with their liquid, and the liquid on every wall
//! but the bin's, which a wet charge leaves on the feed bin, the frame and the screen (what the
//! paper's balance, weighing only what arrives, counts as retained); m(0) from the first
//! snapshot. Particles that a simulation deletes once they reach the bin simply no longer count,
//! which is what the definition asks. Per class (eq. 45) and for the undersize, m is the
//! class's particles with their liquid: the walls' liquid belongs to no class.

use super::error::{Location, ReadError};
use super::snapshot::{Snapshot, Table};
use super::source::{self, DumpFile};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Which particles are in the collecting bin.
#[derive(Clone, Debug, PartialEq)]
pub enum Bin {
    /// The coordinate `axis` (0, 1, 2 for x, y, z) is below `level`.
    Below { axis: usize, level: f64 },
    /// The column is non-zero (e.g. a LIGGGHTS `variable inbin atom "z < 0.02"` dumped as `v_inbin`).
    Flag(String),
}

/// The mass of each particle.
#[derive(Clone, Debug, PartialEq)]
pub enum Mass {
    /// A per-particle mass column (LIGGGHTS `mass`).
    Column(String),
    /// A sphere of the dumped `radius` and this density.
    Density(f64),
}

/// The liquid carried by each particle.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LiquidColumns {
    /// Columns holding the particle's liquid (its film, e.g. `f_liquid`), summed. Also the
    /// columns of liquid in the particle's bridges as if they ruptured now (each particle's
    /// share after the transfer ratio), when the dumps carry them.
    pub columns: Vec<String>,
    /// When set, the columns are volumes and this is the liquid density; otherwise masses.
    pub density: Option<f64>,
}

/// How particles are grouped into size classes.
#[derive(Clone, Debug, PartialEq)]
pub enum Classes {
    /// One class per value of the `type` column; type t is named `names[t - 1]` where given.
    Type { names: Vec<String> },
    /// One class per distinct `radius`, or per interval between `edges` (ascending).
    Radius { edges: Option<Vec<f64>> },
    /// A single class.
    None,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub bin: Bin,
    pub mass: Mass,
    pub liquid: LiquidColumns,
    pub classes: Classes,
    /// Particles of diameter below this are the undersize (t50, t90); without it, all particles.
    pub aperture: Option<f64>,
    /// Mesh-dump cell array summed per wall as that wall's liquid.
    pub wall_liquid: Option<String>,
    /// Walls inside the collecting bin, by name: their liquid has passed. Every other wall's
    /// counts as retained in Y.
    pub bin_walls: Vec<String>,
    /// Seconds per step; without it, times are steps.
    pub timestep: Option<f64>,
}

impl Settings {
    /// What turns the walls' liquid into the particles' unit: volumes become masses when a
    /// liquid density is given (as the tallies convert the particles' columns).
    pub fn wall_factor(&self) -> f64 {
        self.liquid.density.unwrap_or(1.0)
    }
}

/// Mass and liquid of a set of particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Part {
    pub count: u64,
    pub solid: f64,
    pub liquid: f64,
}

impl Part {
    fn add(&mut self, solid: f64, liquid: f64) {
        self.count += 1;
        self.solid += solid;
        self.liquid += liquid;
    }
    pub fn mass(&self) -> f64 {
        self.solid + self.liquid
    }
}

/// Above the bin (retained) and in it (passed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Split {
    pub retained: Part,
    pub passed: Part,
}

/// One particle snapshot reduced to what the analyses need.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    pub step: u64,
    pub classes: BTreeMap<ClassKey, Split>,
    pub undersize: Split,
}

/// Orders classes by type number or by radius.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum ClassKey {
    All,
    Type(i64),
    /// The radius's bit pattern: for positive numbers it orders like the number.
    Radius(u64),
    /// The interval index between radius edges.
    Interval(usize),
}

impl ClassKey {
    pub fn label(&self, classes: &Classes) -> String {
        match (self, classes) {
            (ClassKey::All, _) => "all".into(),
            (ClassKey::Type(t), Classes::Type { names }) => usize::try_from(*t - 1)
                .ok()
                .and_then(|k| names.get(k))
                .cloned()
                .unwrap_or_else(|| format!("type {t}")),
            (ClassKey::Type(t), _) => format!("type {t}"),
            (ClassKey::Radius(bits), _) => format!("r = {}", f64::from_bits(*bits)),
            (ClassKey::Interval(k), Classes::Radius { edges: Some(e) }) => {
                let lo = if *k == 0 {
                    "0".to_string()
                } else {
                    e[k - 1].to_string()
                };
                let hi = e.get(*k).map_or("inf".to_string(), |h| h.to_string());
                format!("r in [{lo}, {hi})")
            }
            (ClassKey::Interval(k), _) => format!("interval {k}"),
        }
    }
}

fn column<'a>(
    file: &Path,
    step: u64,
    table: &'a Table,
    name: &str,
    why: &str,
) -> Result<&'a [f64], ReadError> {
    table.column(name).ok_or_else(|| {
        let have: Vec<&str> = table.names().collect();
        ReadError::new(
            file,
            Location::File,
            format!(
                "snapshot at step {step} has no column needed for {why}; it has: {}",
                have.join(" ")
            ),
        )
        .with_field(name)
    })
}

/// Reduces one particle snapshot.
pub fn tally(settings: &Settings, file: &Path, snapshot: &Snapshot) -> Result<Tally, ReadError> {
    let t = &snapshot.particles;
    let step = snapshot.step;
    let need = |name: &str, why: &str| column(file, step, t, name, why);
    let in_bin: Box<dyn Fn(usize) -> bool> = match &settings.bin {
        Bin::Below { axis, level } => {
            let c = need(["x", "y", "z"][*axis], "the bin region")?;
            let level = *level;
            Box::new(move |i| c[i] < level)
        }
        Bin::Flag(name) => {
            let c = need(name, "the bin flag")?;
            Box::new(move |i| c[i] != 0.0)
        }
    };
    let radius = match (&settings.mass, &settings.classes, settings.aperture) {
        (Mass::Density(_), _, _) | (_, Classes::Radius { .. }, _) | (_, _, Some(_)) => {
            Some(need("radius", "masses, classes or the aperture")?)
        }
        _ => None,
    };
    let mass_column = match &settings.mass {
        Mass::Column(name) => Some(need(name, "the particle mass")?),
        Mass::Density(_) => None,
    };
    let types = match settings.classes {
        Classes::Type { .. } => Some(need("type", "classes by type")?),
        _ => None,
    };
    let liquid: Vec<&[f64]> = settings
        .liquid
        .columns
        .iter()
        .map(|c| need(c, "the liquid"))
        .collect::<Result<_, _>>()?;
    let liquid_factor = settings.liquid.density.unwrap_or(1.0);
    let mut out = Tally {
        step,
        ..Tally::default()
    };
    for i in 0..t.rows() {
        let solid = match (&settings.mass, mass_column, radius) {
            (Mass::Density(rho), _, Some(r)) => {
                rho * 4.0 / 3.0 * std::f64::consts::PI * r[i] * r[i] * r[i]
            }
            (_, Some(m), _) => m[i],
            _ => unreachable!("mass source checked above"),
        };
        let wet = liquid.iter().map(|c| c[i]).sum::<f64>() * liquid_factor;
        let key = match (&settings.classes, types, radius) {
            (Classes::Type { .. }, Some(ty), _) => ClassKey::Type(ty[i] as i64),
            (Classes::Radius { edges: None }, _, Some(r)) => ClassKey::Radius(r[i].to_bits()),
            (Classes::Radius { edges: Some(e) }, _, Some(r)) => {
                ClassKey::Interval(e.partition_point(|&edge| edge <= r[i]))
            }
            _ => ClassKey::All,
        };
        let split = out.classes.entry(key).or_default();
        let undersize = settings
            .aperture
            .is_none_or(|a| 2.0 * radius.map_or(0.0, |r| r[i]) < a);
        let passed = in_bin(i);
        let side = |s: &mut Split| {
            if passed {
                s.passed.add(solid, wet)
            } else {
                s.retained.add(solid, wet)
            }
        };
        side(split);
        if undersize {
            side(&mut out.undersize);
        }
    }
    Ok(out)
}

/// The sum of a cell array over one mesh snapshot.
pub fn wall_sum(file: &Path, snapshot: &Snapshot, array: &str) -> Result<f64, ReadError> {
    Ok(column(
        file,
        snapshot.step,
        &snapshot.cells,
        array,
        "the wall liquid",
    )?
    .iter()
    .sum())
}

/// A whole run, reduced.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// Particle tallies by step.
    pub tallies: Vec<Tally>,
    /// Per wall (mesh dump series), per step: the summed wall-liquid array.
    pub walls: BTreeMap<String, BTreeMap<u64, f64>>,
    pub files: usize,
}

enum Reduced {
    Particles(Tally),
    Wall(String, u64, f64),
}

/// Reads and reduces the dumps `files`.
pub fn analyse(
    settings: &Settings,
    files: &[DumpFile],
    threads: Option<usize>,
) -> Result<Run, ReadError> {
    analyse_with_progress(settings, files, threads, &|| {})
}

/// [`analyse`], calling `file_done` after each file is read.
pub fn analyse_with_progress(
    settings: &Settings,
    files: &[DumpFile],
    threads: Option<usize>,
    file_done: &(dyn Fn() + Sync),
) -> Result<Run, ReadError> {
    let reduced = source::map_snapshots_with_progress(
        files,
        threads,
        |file, snapshot| {
            if snapshot.particles.names().next().is_none() {
                let array = settings.wall_liquid.as_deref().ok_or_else(|| {
                ReadError::new(&file.path, Location::File, "this is a mesh dump: say which cell array is the wall liquid (--wall-liquid ARRAY)")
            })?;
                Ok((
                    file.path.clone(),
                    Reduced::Wall(
                        file.series(),
                        snapshot.step,
                        wall_sum(&file.path, &snapshot, array)?,
                    ),
                ))
            } else {
                Ok((
                    file.path.clone(),
                    Reduced::Particles(tally(settings, &file.path, &snapshot)?),
                ))
            }
        },
        file_done,
    )?;
    let mut run = Run {
        files: files.len(),
        ..Run::default()
    };
    let mut seen: BTreeMap<u64, std::path::PathBuf> = BTreeMap::new();
    for (path, r) in reduced {
        match r {
            Reduced::Particles(t) => {
                if let Some(first) = seen.insert(t.step, path.clone()) {
                    let msg = format!(
                        "step {} is also in {} (two dumps of the same run, or two runs mixed?)",
                        t.step,
                        first.display()
                    );
                    return Err(ReadError::new(&path, Location::File, msg).with_field("TIMESTEP"));
                }
                run.tallies.push(t);
            }
            Reduced::Wall(name, step, value) => {
                if run
                    .walls
                    .entry(name.clone())
                    .or_default()
                    .insert(step, value)
                    .is_some()
                {
                    return Err(ReadError::new(
                        &path,
                        Location::File,
                        format!("wall `{name}` has two dumps of step {step}"),
                    )
                    .with_field("TIMESTEP"));
                }
            }
        }
    }
    run.tallies.sort_by_key(|t| t.step);
    if run.tallies.is_empty() {
        let first = files.first().map_or(Path::new("."), |f| f.path.as_path());
        return Err(ReadError::new(
            first,
            Location::File,
            "no particle snapshots among the inputs",
        ));
    }
    Ok(run)
}

/// A curve over time.
pub type Curve = Vec<(f64, f64)>;

/// The numbers a study quotes.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Characteristics {
    /// Time when 50 % / 90 % of the undersize has passed, if it did.
    pub t50: Option<f64>,
    pub t90: Option<f64>,
    pub final_y: f64,
}

impl Run {
    pub fn time(&self, settings: &Settings, step: u64) -> f64 {
        settings.timestep.map_or(step as f64, |dt| step as f64 * dt)
    }

    pub fn class_keys(&self) -> Vec<ClassKey> {
        let mut keys: Vec<ClassKey> = self
            .tallies
            .iter()
            .flat_map(|t| t.classes.keys().copied())
            .collect();
        keys.sort();
        keys.dedup();
        keys
    }

    fn fraction(&self, settings: &Settings, retained: impl Fn(&Tally) -> f64) -> Curve {
        let initial = retained(&self.tallies[0]);
        self.tallies
            .iter()
            .map(|t| (self.time(settings, t.step), retained(t) / initial))
            .collect()
    }

    /// Y(t) (eq. 44): the particles above the bin with their liquid, and the liquid on the
    /// walls outside it.
    pub fn retained(&self, settings: &Settings) -> Curve {
        self.fraction(settings, |t| {
            t.classes.values().map(|s| s.retained.mass()).sum::<f64>()
                + self.liquid_on_walls_outside_the_bin(settings, t.step)
        })
    }

    /// The liquid on every wall but the bin's at `step` (each wall's last dump at or before
    /// it), in the particles' unit.
    pub fn liquid_on_walls_outside_the_bin(&self, settings: &Settings, step: u64) -> f64 {
        let on_walls: f64 = self
            .walls
            .iter()
            .filter(|(name, _)| !settings.bin_walls.contains(name))
            .filter_map(|(_, by_step)| by_step.range(..=step).next_back().map(|(_, v)| v))
            .sum();
        on_walls * settings.wall_factor()
    }

    /// Y(t) of one class (eq. 45).
    pub fn retained_class(&self, settings: &Settings, key: ClassKey) -> Curve {
        self.fraction(settings, |t| {
            t.classes.get(&key).map_or(0.0, |s| s.retained.mass())
        })
    }

    /// Y(t) of the undersize.
    pub fn retained_undersize(&self, settings: &Settings) -> Curve {
        self.fraction(settings, |t| t.undersize.retained.mass())
    }

    pub fn characteristics(&self, settings: &Settings) -> Characteristics {
        let under = self.retained_undersize(settings);
        Characteristics {
            t50: passing_time(&under, 0.5),
            t90: passing_time(&under, 0.9),
            final_y: self.retained(settings).last().map_or(f64::NAN, |p| p.1),
        }
    }
}

/// The first time at which the passed fraction 1 - Y reaches `fraction`, interpolated
/// linearly between snapshots.
pub fn passing_time(retained: &Curve, fraction: f64) -> Option<f64> {
    let target = 1.0 - fraction;
    if retained.first()?.1 <= target {
        return Some(retained[0].0);
    }
    retained.windows(2).find(|w| w[1].1 <= target).map(|w| {
        let ((t0, y0), (t1, y1)) = (w[0], w[1]);
        if y0 == y1 {
            t1
        } else {
            t0 + (t1 - t0) * (y0 - target) / (y0 - y1)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passing_time_interpolates_the_crossing() {
        let y = vec![(0.0, 1.0), (1.0, 0.8), (2.0, 0.4), (3.0, 0.0)];
        assert_eq!(passing_time(&y, 0.5), Some(1.75));
        assert_eq!(passing_time(&y, 0.9), Some(2.75));
        assert_eq!(passing_time(&vec![(0.0, 1.0), (1.0, 0.9)], 0.5), None);
    }
}
