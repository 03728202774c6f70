//! A screening run of a scene on the native engine: the time loop with progress, dumps, the
//! fraction retained over time (total and per class) and the summary, all written atomically.

use super::dump::{write_dump, write_particles_vtk, write_walls_vtk};
use super::engine::{Engine, EngineError, Timings};
use super::scene::Scene;
use super::Vec3;
use crate::liquid::BridgeKey;
use crate::output::{write_atomic, write_csv};
use crate::plot::{line_chart, Chart, Series};
use crate::post::analysis::{
    self, Bin, Classes, Liquid as PostLiquid, Mass, Run as PostRun, Settings,
};
use crate::post::report;
use crate::post::snapshot::{Snapshot, Table};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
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
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Engine(#[from] EngineError),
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
    pub final_positions: Vec<(u32, Vec3)>,
    pub files: Vec<PathBuf>,
}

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
        liquid: PostLiquid {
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
        let index = |tag: u64| engine.index_of(tag as u32);
        for (key, bridge) in wet.liquid.bridges.sorted() {
            match key {
                BridgeKey::Particles(a, b) => {
                    share[index(a)] += bridge.first_share;
                    share[index(b)] += bridge.volume - bridge.first_share;
                }
                BridgeKey::Wall(a, _) => share[index(a)] += bridge.first_share,
            }
        }
        table.push(LIQUID_COLUMNS[1], share);
    }
    Snapshot {
        step: engine.step,
        particles: table,
        cells: Table::new(0),
    }
}

/// Adds the engine's state now to the post-processor's record of the run.
fn record(engine: &Engine, settings: &Settings, post: &mut PostRun) -> Result<(), RunError> {
    let tally = analysis::tally(settings, Path::new("<native run>"), &snapshot(engine))
        .map_err(|e| RunError::Io(std::io::Error::other(e.to_string())))?;
    post.tallies.push(tally);
    if let Some(wet) = &engine.wet {
        for (w, wall) in engine.walls.walls.iter().enumerate() {
            post.walls
                .entry(wall.name.clone())
                .or_default()
                .insert(engine.step, wet.liquid.wall_liquid(w as u32));
        }
    }
    Ok(())
}

/// Where the liquid is at one time.
#[derive(Clone, Debug, PartialEq)]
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
    match name {
        "screen" => 1,
        "collecting_bin" => 2,
        _ => 0,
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
            crate::liquid::BridgeKey::Particles(..) => groups[1] += bridge.volume,
            crate::liquid::BridgeKey::Wall(_, w) => {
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

/// Runs `scene` to its duration.
pub fn run(scene: &Scene, opts: &Options) -> Result<Outcome, RunError> {
    let started = Instant::now();
    let mut engine = scene.engine(opts.threads)?;
    let s = &scene.file;
    let classes: Vec<String> = s.particles.class.iter().map(|c| c.name.clone()).collect();
    let settings = post_settings(scene);
    let mut post = PostRun::default();
    let dt = engine.settings.dt;
    let total_steps = (s.run.duration / dt).ceil() as u64;
    let sample_every = ((s.output.sample_interval / dt).round() as u64).max(1);
    let dump_every = (s.output.dump_interval > 0.0)
        .then(|| ((s.output.dump_interval / dt).round() as u64).max(1));
    let geometry = &s.apparatus.geometry;
    let bounds = dump_bounds(&engine);
    let mut files = Vec::new();
    if let Some(out) = &opts.out {
        std::fs::create_dir_all(out)?;
        write_atomic(&out.join("scene.toml"), |w| {
            w.write_all(scene.source.as_bytes())
        })?;
        files.push(out.join("scene.toml"));
        files.extend(geometry.write_stl(&out.join("stl"))?);
    }
    let write_snapshot = |engine: &Engine, files: &mut Vec<PathBuf>| -> std::io::Result<()> {
        let Some(out) = &opts.out else { return Ok(()) };
        let dump = out
            .join("dump")
            .join(format!("particles_{}.liggghts", engine.step));
        write_dump(
            &dump,
            engine.step,
            bounds,
            &engine.particles,
            engine.particle_liquid(),
        )?;
        files.push(dump);
        if s.output.vtk {
            let vtk = out
                .join("vtk")
                .join(format!("particles_{}.vtk", engine.step));
            write_particles_vtk(
                &vtk,
                engine.time,
                &engine.particles,
                engine.particle_liquid(),
            )?;
            let walls = out.join("vtk").join(format!("walls_{}.vtk", engine.step));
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
                geometry.wire_facets,
                48,
            )?;
            files.push(vtk);
            files.push(walls);
        }
        Ok(())
    };

    let bar = match opts.progress {
        Progress::Bar => {
            let bar = indicatif::ProgressBar::new(total_steps);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps ({per_sec}, {eta} left) {msg}",
                )
                .expect("the template is valid"),
            );
            Some(bar)
        }
        _ => None,
    };
    record(&engine, &settings, &mut post)?;
    let mut liquid: Vec<LiquidSample> = liquid_sample(&engine).into_iter().collect();
    let liquid_initial = liquid.first().map_or(0.0, LiquidSample::total);
    let mut ledger_drift: f64 = 0.0;
    write_snapshot(&engine, &mut files)?;
    let mut particle_steps = 0u64;
    let mut output = Duration::ZERO;
    let mut next_line = 1;
    let mut last_line = Instant::now();
    let mut warned_fit_range = false;
    // The whole loop runs on the engine's pool: one hand-over, not one per step.
    engine.on_pool(|engine| -> Result<(), RunError> {
        while engine.step < total_steps {
            particle_steps += engine.particles.len() as u64;
            engine.advance()?;
            let writing = Instant::now();
            if engine.step % sample_every == 0 || engine.step == total_steps {
                record(engine, &settings, &mut post)?;
                if let Some(l) = liquid_sample(engine) {
                    ledger_drift =
                        ledger_drift.max((l.total() - liquid_initial).abs() / liquid_initial);
                    liquid.push(l);
                }
            }
            if dump_every.is_some_and(|n| engine.step % n == 0) || engine.step == total_steps {
                write_snapshot(engine, &mut files)?;
            }
            output += writing.elapsed();
            if !warned_fit_range && engine.wet.as_ref().is_some_and(|w| w.out_of_fit_range) {
                warned_fit_range = true;
                let warning = "screen: warning: a bridge formed outside its capillary law's fit range (the law still gives finite values)";
                match &bar {
                    Some(bar) => bar.println(warning),
                    None if opts.progress != Progress::Quiet => eprintln!("{warning}"),
                    None => {}
                }
            }
            if let Some(bar) = &bar {
                if engine.step % 200 == 0 {
                    let y = retained_now(&post, &settings);
                    bar.set_position(engine.step);
                    bar.set_message(format!("t = {:.3} s, retained {:.3}", engine.time, y));
                }
            } else if opts.progress == Progress::Lines
                && (engine.step * 20 >= next_line * total_steps
                    || last_line.elapsed().as_secs() >= LINE_EVERY_S)
            {
                let y = retained_now(&post, &settings);
                if engine.step * 20 >= next_line * total_steps {
                    next_line += 1;
                }
                last_line = Instant::now();
                let rate = particle_steps as f64 / started.elapsed().as_secs_f64();
                eprintln!(
                    "screen: {:>3.0} % t = {:.3} s, {} particles, retained {:.4}, {:.3e} particle-steps/s",
                    100.0 * engine.step as f64 / total_steps as f64,
                    engine.time,
                    engine.particles.len(),
                    y,
                    rate
                );
            }
        }
        Ok(())
    })?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    let p = &engine.particles;
    let mut final_positions: Vec<(u32, Vec3)> = (0..p.len()).map(|i| (p.id[i], p.x[i])).collect();
    final_positions.sort_by_key(|(id, _)| *id);
    let samples = samples_of(&post, &settings);
    let mut outcome = Outcome {
        title: s.title.clone().unwrap_or_default(),
        steps: engine.step,
        dt,
        particles: engine.particles.len() + engine.collected.len(),
        classes,
        samples,
        liquid,
        ledger_drift,
        particle_steps,
        wall_seconds,
        timings: engine.timings,
        output_seconds: output.as_secs_f64(),
        neighbour_builds: engine.rebuilds,
        final_positions,
        files,
    };
    if let Some(out) = &opts.out {
        report::write(out, &settings, &post)?;
        write_results(out, &outcome, &engine)?;
        outcome.files.extend(
            report::FILES
                .iter()
                .chain(["summary.txt"].iter())
                .map(|f| out.join(f))
                .filter(|p| p.exists()),
        );
        if !outcome.liquid.is_empty() {
            outcome
                .files
                .extend(["liquid_groups.csv", "liquid_groups.png"].map(|f| out.join(f)));
        }
    }
    Ok(outcome)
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
    if let Some(first) = o.liquid.first() {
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
    }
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
                "liquid [m3]: particles {:e}, bridges {:e} ({} bridges), walls {:e}, collected {:e}; ledger drift at most {:e}",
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
