//! A screening run of a scene on the native engine: the time loop with progress, dumps, the
//! fraction retained over time (total and per class) and the summary, all written atomically.

use crate::dem::apparatus::Part;
use crate::dem::checkpoint::{self, CheckpointError};
use crate::dem::dump::{write_bridges_vtk, write_dump, write_particles_vtk, write_walls_vtk};
use crate::dem::engine::{Engine, EngineError, Timings};
use crate::dem::scene::Scene;
use crate::dem::Vec3;
use crate::liquid::BridgeKey;
use crate::output::{remove_partials, write_atomic, write_csv, write_dir_atomic};
use crate::plot::{line_chart, Chart, Series};
use crate::post::analysis::{self, Bin, Classes, LiquidColumns, Mass, Run as PostRun, Settings};
use crate::post::report;
use crate::post::snapshot::{Snapshot, Table};
use serde::{Deserialize, Serialize};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Longest silence of the plain progress lines [s] (long runs advance 5 % in hours).
const LINE_EVERY_S: u64 = 60;

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// A bar with rate and time left (on a terminal).
    Bar,
    /// A plain line every 5 % and at least once a minute (logs).
    Lines,
    Quiet,
}

impl Progress {
    /// A bar on a terminal, plain lines otherwise.
    pub fn auto() -> Progress {
        if std::io::stderr().is_terminal() {
            Progress::Bar
        } else {
            Progress::Lines
        }
    }
}

#[derive(Clone, Debug)]
pub struct Options {
    /// Output directory; `None` runs without writing anything.
    pub out: Option<PathBuf>,
    pub threads: usize,
    pub progress: Progress,
    /// Writes a checkpoint into the output directory this often (run time).
    pub checkpoint_every: Option<Duration>,
    /// Resumes from the output directory's checkpoint, if it has one.
    pub resume: bool,
    /// Names the run in progress lines (a campaign's case and seed).
    pub label: String,
    /// Threads the run may take up while it runs, read every [`THREADS_READ_EVERY`] steps (a
    /// campaign raises it as its other runs end); `None`: `threads` throughout. Outputs do not
    /// depend on it.
    pub threads_allowed: Option<Arc<AtomicUsize>>,
}

/// Steps between two readings of [`Options::threads_allowed`].
pub const THREADS_READ_EVERY: u64 = 4096;

impl Default for Options {
    fn default() -> Self {
        Options {
            out: None,
            threads: 1,
            progress: Progress::Quiet,
            checkpoint_every: None,
            resume: false,
            label: "screen".into(),
            threads_allowed: None,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
}

/// One sample of the fraction retained.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub time: f64,
    pub total: f64,
    pub per_class: Vec<f64>,
}

/// What a run reports.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub title: String,
    pub steps: u64,
    pub dt: f64,
    pub particles: usize,
    pub classes: Vec<String>,
    pub samples: Vec<Sample>,
    /// Liquid distribution over time (moist scenes).
    pub liquid: Vec<LiquidSample>,
    /// Largest relative change of the liquid ledger (particles + walls + bridges + removed).
    pub ledger_drift: f64,
    /// Sum over steps of the particles simulated in that step.
    pub particle_steps: u64,
    pub wall_seconds: f64,
    /// The engine's time by phase, and the time spent sampling and writing outputs.
    pub timings: Timings,
    pub output_seconds: f64,
    pub neighbour_builds: u64,
    /// The process's peak resident memory in this sitting \[bytes\], where the system tells it.
    pub peak_memory: Option<u64>,
    /// The resident memory over the run: (simulated time \[s\], bytes), one sample per
    /// `MEMORY_INTERVAL`, where the system tells it (a resumed run's samples after the resume
    /// are of its new process).
    pub memory: Vec<(f64, u64)>,
    pub final_positions: Vec<(u32, Vec3)>,
    pub files: Vec<PathBuf>,
}

/// The peak resident memory of this process [bytes] (Linux: `VmHWM` of /proc/self/status).
fn peak_memory() -> Option<u64> {
    memory_status("VmHWM:")
}

/// The resident memory of this process now [bytes] (Linux: `VmRSS` of /proc/self/status).
fn resident_memory() -> Option<u64> {
    memory_status("VmRSS:")
}

fn memory_status(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The resident memory over time, one row per sample.
pub const MEMORY_FILE: &str = "memory.csv";

/// The resident memory half-way through the run (start-up and the charge's bridges behind it)
/// and the most it reached after: a run whose memory grows with its steps shows it as a second
/// half above the first. `None` without samples.
pub fn memory_growth(memory: &[(f64, u64)]) -> Option<(u64, u64)> {
    let (start, end) = (memory.first()?.0, memory.last()?.0);
    let half = 0.5 * (start + end);
    let at_half = memory.iter().take_while(|(t, _)| *t <= half).last()?.1;
    let after = memory
        .iter()
        .filter(|(t, _)| *t > half)
        .map(|&(_, b)| b)
        .max()
        .unwrap_or(at_half);
    Some((at_half, after))
}

/// Simulated time between two samples of the resident memory [s]: a run's memory changes
/// slowly, and a long run should not carry thousands of samples of it.
const MEMORY_INTERVAL: f64 = 0.1;

/// Column names of a run's per-particle liquid, as the LIGGGHTS fix dumps them (`f_wet[1]`: the
/// particle's own liquid, `f_wet[5]`: its shares of its bridges as if they ruptured now); the
/// native engine hands the post-processor the same columns.
pub const LIQUID_COLUMNS: [&str; 2] = ["f_wet[1]", "f_wet[5]"];

/// How the post-processor reads a screening run of `scene`, whichever engine ran it: the bin
/// below the collecting bin's rim, classes by type named after the scene's classes, the
/// undersize below the aperture, times in seconds.
pub fn post_settings(scene: &Scene) -> Settings {
    let s = &scene.file;
    let moist = scene.is_moist();
    Settings {
        bin: Bin::Below {
            axis: 2,
            level: s.apparatus.geometry.bin_top(),
        },
        mass: Mass::Column("mass".into()),
        liquid: LiquidColumns {
            columns: if moist {
                LIQUID_COLUMNS.map(String::from).to_vec()
            } else {
                Vec::new()
            },
            density: s.liquid.as_ref().filter(|_| moist).map(|l| l.density),
        },
        classes: Classes::Type {
            names: s.particles.class.iter().map(|c| c.name.clone()).collect(),
        },
        aperture: Some(s.apparatus.geometry.aperture),
        wall_liquid: moist.then(|| "liquid_volume".to_string()),
        bin_walls: vec![Part::CollectingBin.name().to_string()],
        timestep: Some(scene.time_step()),
    }
}

/// The engine's particles as the post-processor reads a dump: type, z, radius, mass and, in a
/// moist run, the liquid columns of [`LIQUID_COLUMNS`].
fn snapshot(engine: &Engine) -> Snapshot {
    let p = &engine.particles;
    let mut table = Table::new(p.len());
    table.push("type", p.kind.iter().map(|&k| k as f64 + 1.0).collect());
    table.push("z", p.x.iter().map(|x| x.z).collect());
    table.push("radius", p.radius.clone());
    table.push("mass", p.mass.clone());
    if let Some(wet) = &engine.wet {
        table.push(LIQUID_COLUMNS[0], wet.particle_liquid.clone());
        let mut share = vec![0.0; p.len()];
        for part in wet.liquid.bridges.particle_parts() {
            share[engine.index_of(part.tag as u32)] += part.share;
        }
        table.push(LIQUID_COLUMNS[1], share);
    }
    Snapshot {
        step: engine.step,
        particles: table,
        cells: Table::new(0),
    }
}

/// Adds the engine's state now to the post-processor's record of the run: each wall's liquid
/// with its shares of its bridges as if they ruptured now, as the particles' columns hold
/// theirs, so that the record accounts for every drop.
fn record(engine: &Engine, settings: &Settings, post: &mut PostRun) -> Result<(), RunError> {
    let tally = analysis::tally(settings, Path::new("<native run>"), &snapshot(engine))
        .map_err(|e| RunError::Io(std::io::Error::other(e.to_string())))?;
    post.tallies.push(tally);
    if let Some(wet) = &engine.wet {
        let mut on_walls: Vec<f64> = (0..engine.walls.walls.len())
            .map(|w| wet.liquid.wall_liquid(w as u32))
            .collect();
        wet.liquid.bridges.add_wall_shares(&mut on_walls);
        for (wall, liquid) in engine.walls.walls.iter().zip(on_walls) {
            post.walls
                .entry(wall.name.clone())
                .or_default()
                .insert(engine.step, liquid);
        }
    }
    Ok(())
}

/// Where the liquid is at one time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LiquidSample {
    pub time: f64,
    /// On particles still in the apparatus.
    pub particles: f64,
    pub bridges: f64,
    /// Per wall, in wall order.
    pub walls: Vec<f64>,
    /// Left with collected particles.
    pub removed: f64,
    /// The paper's three groups (Fig. 15), bridges split as if they ruptured now: feed bin,
    /// side walls and outlet; screen wires and the material on the screen; collected material
    /// and the collecting bin.
    pub groups: [f64; 3],
}

impl LiquidSample {
    pub fn total(&self) -> f64 {
        self.particles + self.bridges + self.walls.iter().sum::<f64>() + self.removed
    }
}

/// The paper's group of each wall: 0 feed bin, side walls, outlet; 1 screen; 2 collecting bin.
fn wall_group(name: &str) -> usize {
    if name == Part::Screen.name() {
        1
    } else if name == Part::CollectingBin.name() {
        2
    } else {
        0
    }
}

fn liquid_sample(engine: &Engine) -> Option<LiquidSample> {
    let wet = engine.wet.as_ref()?;
    let particles: f64 = wet.particle_liquid.iter().sum();
    let walls: Vec<f64> = (0..engine.walls.walls.len())
        .map(|w| wet.liquid.wall_liquid(w as u32))
        .collect();
    let removed = wet.liquid.removed();
    let mut groups = [0.0; 3];
    groups[1] += particles;
    groups[2] += removed;
    for (w, l) in walls.iter().enumerate() {
        groups[wall_group(&engine.walls.walls[w].name)] += l;
    }
    let mut bridges = 0.0;
    for (key, bridge) in wet.liquid.bridges.sorted() {
        bridges += bridge.volume;
        match key {
            BridgeKey::Particles(..) => groups[1] += bridge.volume,
            BridgeKey::Wall(_, w) => {
                groups[1] += bridge.first_share;
                groups[wall_group(&engine.walls.walls[w as usize].name)] +=
                    bridge.volume - bridge.first_share;
            }
        }
    }
    Some(LiquidSample {
        time: engine.time,
        particles,
        bridges,
        walls,
        removed,
        groups,
    })
}

/// What a run has recorded so far beside the engine's state: a checkpoint holds both.
#[derive(Default, Serialize, Deserialize)]
struct Record {
    post: PostRun,
    liquid: Vec<LiquidSample>,
    ledger_drift: f64,
    particle_steps: u64,
    files: Vec<PathBuf>,
    /// Run time of the sittings before this one [s].
    earlier_seconds: f64,
    output_seconds: f64,
    memory: Vec<(f64, u64)>,
}

impl Record {
    /// Samples the fraction retained and the liquid now.
    fn sample(&mut self, engine: &Engine, settings: &Settings) -> Result<(), RunError> {
        record(engine, settings, &mut self.post)?;
        if let Some(l) = liquid_sample(engine) {
            let initial = self.liquid.first().map_or(l.total(), LiquidSample::total);
            self.ledger_drift = self.ledger_drift.max((l.total() - initial).abs() / initial);
            self.liquid.push(l);
        }
        let due = self
            .memory
            .last()
            .is_none_or(|&(t, _)| engine.time >= t + MEMORY_INTERVAL);
        if due {
            if let Some(bytes) = resident_memory() {
                self.memory.push((engine.time, bytes));
            }
        }
        Ok(())
    }
}

/// Runs `scene` to its duration, from the output directory's checkpoint when resuming.
pub fn run(scene: &Scene, opts: &Options) -> Result<Outcome, RunError> {
    let started = Instant::now();
    let mut engine = scene.engine(opts.threads)?;
    let s = &scene.file;
    let settings = post_settings(scene);
    let dt = engine.settings.dt;
    let total_steps = (s.run.duration / dt).ceil() as u64;
    let sample_every = ((s.output.sample_interval / dt).round() as u64).max(1);
    let dump_every = (s.output.dump_interval > 0.0)
        .then(|| ((s.output.dump_interval / dt).round() as u64).max(1));
    let bounds = dump_bounds(&engine);
    let checkpoint_file = opts.out.as_ref().map(|out| out.join(checkpoint::FILE));
    let mut rec = begin(
        scene,
        opts,
        &mut engine,
        &settings,
        bounds,
        checkpoint_file.as_deref(),
    )?;
    let earlier = rec.earlier_seconds;
    let mut progress = Reporter::new(opts, total_steps, &engine);
    let mut last_checkpoint = Instant::now();
    let allowed = || {
        (opts.threads_allowed.as_ref()).map_or(opts.threads, |a| a.load(Ordering::Relaxed).max(1))
    };
    let mut threads = opts.threads;
    while engine.step < total_steps {
        // The loop runs on the engine's pool (one hand-over, not one per step), left only to
        // take up another thread count.
        engine.on_pool(|engine| -> Result<(), RunError> {
            while engine.step < total_steps {
                rec.particle_steps += engine.particles.len() as u64;
                engine.advance()?;
                let writing = Instant::now();
                if engine.step % sample_every == 0 || engine.step == total_steps {
                    rec.sample(engine, &settings)?;
                }
                if dump_every.is_some_and(|n| engine.step % n == 0) || engine.step == total_steps {
                    write_snapshot(scene, opts, bounds, engine, &mut rec.files)?;
                }
                if let (Some(file), Some(every)) = (&checkpoint_file, opts.checkpoint_every) {
                    if last_checkpoint.elapsed() >= every && engine.step < total_steps {
                        rec.earlier_seconds = earlier + started.elapsed().as_secs_f64();
                        checkpoint::save(file, &scene.source, engine, &rec)?;
                        last_checkpoint = Instant::now();
                    }
                }
                rec.output_seconds += writing.elapsed().as_secs_f64();
                progress.show(engine, &rec, &settings);
                if engine.step % THREADS_READ_EVERY == 0 && allowed() != threads {
                    break;
                }
            }
            Ok(())
        })?;
        if allowed() != threads {
            threads = allowed();
            engine.set_threads(threads)?;
            if opts.progress != Progress::Quiet {
                eprintln!(
                    "{}: on {threads} threads from t = {:.4} s",
                    opts.label, engine.time
                );
            }
        }
    }
    progress.finish();
    let wall_seconds = earlier + started.elapsed().as_secs_f64();
    let p = &engine.particles;
    let mut final_positions: Vec<(u32, Vec3)> = (0..p.len()).map(|i| (p.id[i], p.x[i])).collect();
    final_positions.sort_by_key(|(id, _)| *id);
    let mut outcome = Outcome {
        title: s.title.clone().unwrap_or_default(),
        steps: engine.step,
        dt,
        particles: engine.particles.len() + engine.collected.len(),
        classes: s.particles.class.iter().map(|c| c.name.clone()).collect(),
        samples: samples_of(&rec.post, &settings),
        liquid: rec.liquid,
        ledger_drift: rec.ledger_drift,
        particle_steps: rec.particle_steps,
        wall_seconds,
        timings: engine.timings,
        output_seconds: rec.output_seconds,
        neighbour_builds: engine.rebuilds,
        peak_memory: peak_memory(),
        memory: rec.memory,
        final_positions,
        files: rec.files,
    };
    if let Some(out) = &opts.out {
        write_outputs(out, &settings, &rec.post, &mut outcome, &engine)?;
    }
    if let Some(file) = &checkpoint_file {
        match std::fs::remove_file(file) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e.into()),
            _ => {}
        }
    }
    Ok(outcome)
}

/// What the run in `run_dir`, stopped or under way, has recorded up to its last checkpoint,
/// written as the run writes it at its end (fraction retained, counts, liquid, their plots and
/// summary) into `into`, which it replaces whole; the run's own directory stays as it is.
/// Returns the simulated time reached, `None` for a run without a checkpoint yet.
pub fn write_so_far(scene: &Scene, run_dir: &Path, into: &Path) -> Result<Option<f64>, RunError> {
    let Some((_, rec)) =
        checkpoint::load::<Record>(&run_dir.join(checkpoint::FILE), &scene.source)?
    else {
        return Ok(None);
    };
    let settings = post_settings(scene);
    write_dir_atomic(into, |dir| {
        report::write(dir, &settings, &rec.post).map(|_| ())
    })?;
    Ok(rec.post.retained(&settings).last().map(|&(time, _)| time))
}

/// The run's record: from the checkpoint when resuming from one (the engine restored to it,
/// any half-written files of the stopped sitting removed), or new, with the scene, the meshes
/// and the first sample and snapshot written.
fn begin(
    scene: &Scene,
    opts: &Options,
    engine: &mut Engine,
    settings: &Settings,
    bounds: (Vec3, Vec3),
    checkpoint_file: Option<&Path>,
) -> Result<Record, RunError> {
    let resumed = match (checkpoint_file, opts.resume) {
        (Some(file), true) => checkpoint::load::<Record>(file, &scene.source)?,
        _ => None,
    };
    match resumed {
        Some((state, rec)) => {
            engine.restore(state);
            if let Some(out) = &opts.out {
                for dir in [out.clone(), out.join("dump"), out.join("vtk")] {
                    remove_partials(&dir)?;
                }
            }
            if opts.progress != Progress::Quiet {
                eprintln!(
                    "{}: resuming at t = {:.4} s (step {})",
                    opts.label, engine.time, engine.step
                );
            }
            Ok(rec)
        }
        None => {
            let mut rec = Record::default();
            if let Some(out) = &opts.out {
                std::fs::create_dir_all(out)?;
                write_atomic(&out.join("scene.toml"), |w| {
                    w.write_all(scene.source.as_bytes())
                })?;
                rec.files.push(out.join("scene.toml"));
                rec.files
                    .extend(scene.file.apparatus.geometry.write_stl(&out.join("stl"))?);
            }
            rec.sample(engine, settings)?;
            write_snapshot(scene, opts, bounds, engine, &mut rec.files)?;
            Ok(rec)
        }
    }
}

/// The post-processor's outputs and the run's own, listed in the outcome's files.
fn write_outputs(
    out: &Path,
    settings: &Settings,
    post: &PostRun,
    outcome: &mut Outcome,
    engine: &Engine,
) -> Result<(), RunError> {
    report::write(out, settings, post)?;
    write_results(out, outcome, engine)?;
    outcome.files.extend(
        report::FILES
            .iter()
            .chain(["summary.txt", MEMORY_FILE].iter())
            .map(|f| out.join(f))
            .filter(|p| p.exists()),
    );
    if !outcome.liquid.is_empty() {
        outcome
            .files
            .extend(["liquid_groups.csv", "liquid_groups.png"].map(|f| out.join(f)));
    }
    Ok(())
}

/// Writes the particles (and with VTK output, the walls) at the engine's step.
fn write_snapshot(
    scene: &Scene,
    opts: &Options,
    bounds: (Vec3, Vec3),
    engine: &Engine,
    files: &mut Vec<PathBuf>,
) -> std::io::Result<()> {
    let Some(out) = &opts.out else { return Ok(()) };
    // LIGGGHTS's names: the step in each file's name, one folder per format.
    let file = |folder: &str, stem: &str, ext: &str| {
        out.join(folder)
            .join(format!("{stem}_{}.{ext}", engine.step))
    };
    let dump = file("dump", "particles", "liggghts");
    write_dump(
        &dump,
        engine.step,
        bounds,
        &engine.particles,
        engine.particle_liquid(),
    )?;
    files.push(dump);
    if scene.file.output.vtk {
        let vtk = file("vtk", "particles", "vtk");
        write_particles_vtk(
            &vtk,
            engine.time,
            &engine.particles,
            engine.particle_liquid(),
        )?;
        let walls = file("vtk", "walls", "vtk");
        let wall_liquid: Vec<f64> = (0..engine.walls.walls.len())
            .map(|w| {
                engine
                    .wet
                    .as_ref()
                    .map_or(0.0, |wet| wet.liquid.wall_liquid(w as u32))
            })
            .collect();
        write_walls_vtk(
            &walls,
            engine.time,
            &engine.walls,
            &wall_liquid,
            scene.file.apparatus.geometry.wire_facets,
            48,
        )?;
        files.push(vtk);
        files.push(walls);
        if let Some(wet) = &engine.wet {
            let bridges = file("vtk", "bridges", "vtk");
            write_bridges_vtk(
                &bridges,
                engine.time,
                &engine.particles,
                |tag| engine.index_of(tag as u32),
                &wet.liquid.bridges.sorted(),
                &engine.walls,
            )?;
            files.push(bridges);
        }
    }
    Ok(())
}

/// The run's progress as a bar or as plain lines, with the simulated time, the fraction
/// retained and the time left.
struct Reporter {
    mode: Progress,
    label: String,
    bar: Option<indicatif::ProgressBar>,
    total_steps: u64,
    /// The start of this sitting and the run's particle-steps then (at the first report), for
    /// the rate and the time left.
    started: Instant,
    sitting_from: Option<u64>,
    next_line: u64,
    last_line: Instant,
    warned_fit_range: bool,
}

impl Reporter {
    fn new(opts: &Options, total_steps: u64, engine: &Engine) -> Reporter {
        let bar = (opts.progress == Progress::Bar).then(|| {
            let bar = indicatif::ProgressBar::new(total_steps);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{prefix} {spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps ({per_sec}, {eta} left) {msg}",
                )
                .expect("the template is valid"),
            );
            bar.set_prefix(opts.label.clone());
            bar.set_position(engine.step);
            bar.reset_eta();
            bar
        });
        Reporter {
            mode: opts.progress,
            label: opts.label.clone(),
            bar,
            total_steps,
            started: Instant::now(),
            sitting_from: None,
            next_line: engine.step * 20 / total_steps.max(1) + 1,
            last_line: Instant::now(),
            // A resumed run warned in its first sitting.
            warned_fit_range: engine.wet.as_ref().is_some_and(|w| w.out_of_fit_range),
        }
    }

    fn show(&mut self, engine: &Engine, rec: &Record, settings: &Settings) {
        if !self.warned_fit_range && engine.wet.as_ref().is_some_and(|w| w.out_of_fit_range) {
            self.warned_fit_range = true;
            let warning = format!("{}: warning: a bridge formed outside its capillary law's fit range (the law still gives finite values)", self.label);
            match &self.bar {
                Some(bar) => bar.println(warning),
                None if self.mode != Progress::Quiet => eprintln!("{warning}"),
                None => {}
            }
        }
        let sitting_from = *self.sitting_from.get_or_insert(rec.particle_steps);
        let total = self.total_steps;
        if let Some(bar) = &self.bar {
            if engine.step.is_multiple_of(200) {
                let y = retained_now(&rec.post, settings);
                bar.set_position(engine.step);
                bar.set_message(format!("t = {:.3} s, retained {:.3}", engine.time, y));
            }
        } else if self.mode == Progress::Lines
            && (engine.step * 20 >= self.next_line * total
                || self.last_line.elapsed().as_secs() >= LINE_EVERY_S)
        {
            if engine.step * 20 >= self.next_line * total {
                self.next_line += 1;
            }
            self.last_line = Instant::now();
            let sitting = self.started.elapsed().as_secs_f64();
            let rate = (rec.particle_steps - sitting_from) as f64 / sitting;
            // Spheres only leave a screening run, so the spheres there now for every step left
            // bound the work; counting steps alone would price the last seconds, when a tenth of
            // the charge is left, at the full bed's cost.
            let left = ((total - engine.step) * engine.particles.len() as u64) as f64 / rate;
            eprintln!(
                "{}: {:>3.0} % t = {:.3} s, {} particles, retained {:.4}, {:.3e} particle-steps/s, at most {:.0} s left",
                self.label,
                100.0 * engine.step as f64 / total as f64,
                engine.time,
                engine.particles.len(),
                retained_now(&rec.post, settings),
                rate,
                left
            );
        }
    }

    fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The fraction retained of the last record (the progress lines show it).
fn retained_now(post: &PostRun, settings: &Settings) -> f64 {
    post.retained(settings).last().map_or(1.0, |p| p.1)
}

/// The run's fraction retained, total and per class, as the post-processor computes it.
fn samples_of(post: &PostRun, settings: &Settings) -> Vec<Sample> {
    let total = post.retained(settings);
    let per_class: Vec<_> = post
        .class_keys()
        .into_iter()
        .map(|k| post.retained_class(settings, k))
        .collect();
    total
        .iter()
        .enumerate()
        .map(|(i, &(time, y))| Sample {
            time,
            total: y,
            per_class: per_class.iter().map(|c| c[i].1).collect(),
        })
        .collect()
}

/// Box for the dumps: the walls' extent widened by the motion.
fn dump_bounds(engine: &Engine) -> (Vec3, Vec3) {
    let (lo, hi) = engine
        .walls
        .extent()
        .unwrap_or((Vec3::repeat(-1.0), Vec3::repeat(1.0)));
    let reach = engine
        .walls
        .groups
        .iter()
        .filter_map(|g| g.motion.map(|m| m.reach()))
        .fold(0.0, f64::max);
    let p = &engine.particles;
    let (mut lo, mut hi) = (lo - Vec3::repeat(reach), hi + Vec3::repeat(reach));
    for x in &p.x {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    (lo, hi)
}

/// What only the native engine knows, beside the post-processor's files: the liquid in bridges,
/// the ledger and the paper's three groups over time, and the summary.
fn write_results(out: &Path, o: &Outcome, engine: &Engine) -> Result<(), RunError> {
    write_liquid_groups(out, o, engine)?;
    if !o.memory.is_empty() {
        let rows = o
            .memory
            .iter()
            .map(|&(t, bytes)| vec![format!("{t}"), format!("{bytes}")]);
        write_csv(&out.join(MEMORY_FILE), &["time_s", "resident_bytes"], rows)?;
    }
    write_summary(out, o, engine)
}

/// `liquid_groups.csv/png` of a moist run: the liquid per wall and in the paper's groups.
fn write_liquid_groups(out: &Path, o: &Outcome, engine: &Engine) -> Result<(), RunError> {
    let Some(first) = o.liquid.first() else {
        return Ok(());
    };
    let names: Vec<String> = engine
        .walls
        .walls
        .iter()
        .map(|w| format!("wall_{}", w.name))
        .collect();
    let mut header: Vec<&str> = vec!["time_s", "particles", "bridges"];
    header.extend(names.iter().map(String::as_str));
    header.extend([
        "removed",
        "total",
        "ledger_drift",
        "feed_side_outlet",
        "screen_and_material",
        "collected_and_bin",
    ]);
    let initial = first.total();
    let rows = o.liquid.iter().map(|l| {
        let mut row = vec![l.time, l.particles, l.bridges];
        row.extend(&l.walls);
        row.extend([l.removed, l.total(), (l.total() - initial).abs() / initial]);
        row.extend(l.groups);
        row.into_iter().map(|v| format!("{v}")).collect::<Vec<_>>()
    });
    write_csv(&out.join("liquid_groups.csv"), &header, rows)?;
    let labels = [
        "feed bin, side walls, outlet",
        "screen wires and material on it",
        "collected material and bin",
    ];
    let mut series: Vec<Series> = (0..3)
        .map(|g| {
            Series::line(
                labels[g],
                o.liquid
                    .iter()
                    .map(|l| (l.time, l.groups[g] / initial))
                    .collect(),
            )
        })
        .collect();
    series.push(Series::line(
        "in bridges",
        o.liquid
            .iter()
            .map(|l| (l.time, l.bridges / initial))
            .collect(),
    ));
    let chart = Chart {
        title: format!("Liquid distribution: {}", o.title),
        x_label: "t [s]".into(),
        y_label: "fraction of the liquid [-]".into(),
    };
    line_chart(&out.join("liquid_groups.png"), &chart, &series)?;
    Ok(())
}

/// `summary.txt`: the run's figures in words.
fn write_summary(out: &Path, o: &Outcome, engine: &Engine) -> Result<(), RunError> {
    let last = o
        .samples
        .last()
        .expect("a run has at least its initial sample");
    write_atomic(&out.join("summary.txt"), |w| {
        writeln!(w, "{}", o.title)?;
        writeln!(
            w,
            "engine: native (wetdem), dt = {:e} s, {} steps, t_end = {} s",
            o.dt, o.steps, last.time
        )?;
        writeln!(
            w,
            "particles: {} inserted, {} collected",
            o.particles,
            engine.collected.len()
        )?;
        writeln!(w, "fraction retained at the end: {:.6} (total)", last.total)?;
        for (c, y) in o.classes.iter().zip(&last.per_class) {
            writeln!(w, "  {c}: {y:.6}")?;
        }
        if let (Some(l), Some(wet)) = (o.liquid.last(), engine.wet.as_ref()) {
            writeln!(
                w,
                "liquid [m3]: particles {:e}, bridges {:e} ({} bridges), walls {:e}, collected {:e}; ledger drift at most {:e} of the liquid",
                l.particles,
                l.bridges,
                wet.liquid.bridges.len(),
                l.walls.iter().sum::<f64>(),
                l.removed,
                o.ledger_drift
            )?;
            if wet.out_of_fit_range {
                writeln!(w, "warning: bridges formed outside the capillary law's fit range (finite values used)")?;
            }
            if wet.transfer_faults > 0 {
                writeln!(
                    w,
                    "warning: {} transfer ratios outside [0, 1] were clamped",
                    wet.transfer_faults
                )?;
            }
        }
        writeln!(
            w,
            "run time: {:.1} s, {:.3e} particle-steps/s, {} neighbour-list builds",
            o.wall_seconds,
            o.particle_steps as f64 / o.wall_seconds,
            o.neighbour_builds
        )?;
        if let Some(bytes) = o.peak_memory {
            writeln!(
                w,
                "peak memory: {:.1} MiB (this sitting)",
                bytes as f64 / (1 << 20) as f64
            )?;
        }
        if let Some(growth) = memory_growth(&o.memory) {
            writeln!(
                w,
                "resident memory: {:.1} MiB half-way through the run, at most {:.1} MiB after ({MEMORY_FILE})",
                growth.0 as f64 / (1 << 20) as f64,
                growth.1 as f64 / (1 << 20) as f64,
            )?;
        }
        writeln!(w, "time by phase, s and ns per particle-step:")?;
        let phases = o.timings.phases();
        let accounted: f64 = phases.iter().map(|(_, t)| t).sum::<f64>() + o.output_seconds;
        let rows = phases.into_iter().chain([
            ("output", o.output_seconds),
            ("other", o.wall_seconds - accounted),
        ]);
        for (name, seconds) in rows {
            writeln!(
                w,
                "  {name:<22} {seconds:>9.2} {:>9.1}",
                seconds * 1e9 / o.particle_steps.max(1) as f64
            )?;
        }
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::memory_growth;

    /// A run whose memory keeps growing shows a second half above its half-way value; one that
    /// settled does not, whatever it did before.
    #[test]
    fn memory_growth_compares_the_second_half_with_the_half_way_value() {
        let settled = [(0.0, 10), (1.0, 30), (2.0, 40), (3.0, 40), (4.0, 39)];
        assert_eq!(memory_growth(&settled), Some((40, 40)));
        let leaking: Vec<(f64, u64)> = (0..=10).map(|k| (k as f64, 100 + 5 * k)).collect();
        assert_eq!(memory_growth(&leaking), Some((125, 150)));
        assert_eq!(memory_growth(&[(0.5, 7)]), Some((7, 7)));
        assert_eq!(memory_growth(&[]), None);
    }
}
