//! `wetdem screen`: a moist batch screening run, on the native engine or in LIGGGHTS.

use super::CliResult;
use std::path::{Path, PathBuf};
use wetdem::dem::scene::{Scene, Setting};
use wetdem::liggghts_case::{Case, RESUME_SCRIPT, SAMPLES, SCRIPT, WALL_DUMPS};
use wetdem::screening::{post_settings, run as run_scene, Options, Progress};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum Engine {
    /// wetdem's own DEM.
    Native,
    /// Debian's LIGGGHTS with the liquidbridge fix, through a generated case directory.
    Liggghts,
}

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); without it, the built-in moist scene.
    scene: Option<PathBuf>,
    /// One of the paper's 18 Table 4 cases (full charge, 20 s) instead of a scene file.
    #[arg(long, conflicts_with = "scene", value_parser = clap::value_parser!(u32).range(1..=18))]
    case: Option<u32>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Worker threads (results are identical for any number).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: u32,
    /// Write the scene (built-in or --case) as TOML to this file and stop.
    #[arg(long)]
    write_scene: Option<PathBuf>,
    /// The engine that runs the scene.
    #[arg(long, value_enum, default_value = "native")]
    engine: Engine,
    /// MPI ranks of a LIGGGHTS run.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
    np: u32,
    /// Resume from OUT's checkpoint (a native run stopped before its end, bit-identical to a
    /// run that was never stopped) or from the latest complete restart file of OUT's LIGGGHTS
    /// case (the same case; complete: a later sample exists); without one, start from the
    /// beginning.
    #[arg(long)]
    resume: bool,
    /// Seconds of run time between two checkpoints of a native run (0: none).
    #[arg(long, default_value_t = 600.0, value_name = "SECONDS", value_parser = non_negative)]
    checkpoint_every: f64,
    /// Write the scene's LIGGGHTS case (in.screen, STL meshes, start.data) into DIR and stop.
    #[arg(long, value_name = "DIR")]
    write_case: Option<PathBuf>,
    /// Set a key of the scene (repeatable): its dotted path and a TOML value, e.g.
    /// `liquid.capillary=young-laplace`, `motion.amplitude=[3.5e-5, 0, 4.5e-4]`,
    /// `particles.class.0.diameter=0.005`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<Setting>,
}

pub fn run(args: Args) -> CliResult {
    let scene = match (&args.scene, args.case) {
        (Some(path), _) => Scene::load(path)?,
        (None, Some(n)) => Scene::case(n as usize)?,
        (None, None) => Scene::builtin(),
    }
    .with_settings(&args.settings)?;
    if let Some(path) = &args.write_scene {
        let text = scene.to_toml();
        wetdem::output::write_atomic(path, |w| std::io::Write::write_all(w, text.as_bytes()))?;
        eprintln!("screen: scene written to {}", path.display());
        return Ok(());
    }
    if let Some(dir) = &args.write_case {
        Case::of(&scene)?.write(dir)?;
        eprintln!(
            "screen: LIGGGHTS case written to {}; run it there with `wetdem liggghts {SCRIPT}`",
            dir.display()
        );
        return Ok(());
    }
    if args.engine == Engine::Liggghts {
        return run_liggghts(&scene, &args.out, args.np as usize, args.resume);
    }
    if args.np != 1 {
        return Err("--np is for --engine liggghts (the native engine takes --threads)".into());
    }
    eprintln!(
        "screen: {} ({})",
        scene.file.title.as_deref().unwrap_or("untitled"),
        scene.name
    );
    let opts = Options {
        out: Some(args.out.clone()),
        threads: args.threads as usize,
        progress: Progress::auto(),
        checkpoint_every: (args.checkpoint_every > 0.0)
            .then(|| std::time::Duration::from_secs_f64(args.checkpoint_every)),
        resume: args.resume,
        label: "screen".into(),
        threads_allowed: None,
    };
    let outcome = run_scene(&scene, &opts)?;
    let last = outcome.samples.last().expect("a run has samples");
    eprintln!(
        "screen: done: {} steps of {:.3e} s, {:.1} s run time, fraction retained {:.4}; outputs in {}",
        outcome.steps,
        outcome.dt,
        outcome.wall_seconds,
        last.total,
        args.out.display()
    );
    Ok(())
}

/// Writes the case into OUT/case, runs it there in LIGGGHTS and post-processes its dumps into OUT,
/// in the same files a native run writes. With `resume`, a case of the same scene already in
/// OUT/case continues from its latest restart file that a later sample proves complete.
pub(super) fn run_liggghts(scene: &Scene, out: &Path, ranks: usize, resume: bool) -> CliResult {
    if !wetdem::liggghts::AVAILABLE {
        return Err(wetdem::liggghts::INSTALL_HINT.into());
    }
    let case = Case::of(scene)?;
    let dir = out.join("case");
    let restart = if resume {
        case.resume_point(&dir)?
    } else {
        None
    };
    let script = match &restart {
        Some(point) => {
            for (step, aside) in &point.set_aside {
                eprintln!(
                    "screen: the restart file of step {step} has no later sample (the run may have \
                     stopped while writing it): set aside as {}",
                    aside.display()
                );
            }
            eprintln!(
                "screen: resuming the case in {} from step {}",
                dir.display(),
                point.step
            );
            RESUME_SCRIPT
        }
        None => {
            case.write(&dir)?;
            SCRIPT
        }
    };
    eprintln!(
        "screen: {} in LIGGGHTS on {ranks} rank(s): {} steps of {:.3e} s; case in {}",
        scene.file.title.as_deref().unwrap_or("untitled"),
        case.schedule.total_steps,
        case.schedule.dt,
        dir.display()
    );
    let started = std::time::Instant::now();
    let here = std::env::current_dir()?;
    std::env::set_current_dir(&dir)?;
    let run = wetdem::liggghts::Run {
        script: PathBuf::from(script),
        vars: Vec::new(),
        switches: Vec::new(),
    };
    let result = if ranks > 1 {
        run.run_under_mpirun(ranks)
    } else {
        run.run_in_process()
    };
    std::env::set_current_dir(here)?;
    result?;
    let seconds = started.elapsed().as_secs_f64();
    let settings = post_settings(scene);
    let mut inputs = vec![dir.join(SAMPLES)];
    if scene.is_moist() {
        inputs.push(dir.join(WALL_DUMPS));
    }
    let files = wetdem::post::source::collect(&inputs)?;
    let post = wetdem::post::analysis::analyse(&settings, &files, None)?;
    let c = wetdem::post::report::write(out, &settings, &post)?;
    eprintln!(
        "screen: done in {seconds:.1} s: fraction retained {:.4}; outputs in {}",
        c.final_y,
        out.display()
    );
    Ok(())
}

/// A number of seconds, zero or more.
pub(super) fn non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("`{text}` is not a number of seconds (0 or more)")),
    }
}
