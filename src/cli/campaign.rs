//! `wetdem campaign`: Table 4's cases by seeds, resumable, with one summary row per run.

use super::screen::{non_negative, run_liggghts, Engine};
use super::CliResult;
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use wetdem::campaign::{parse_cases, Plan, RunSpec, TIMING};
use wetdem::output::write_atomic;
use wetdem::screening::{
    memory_growth, run as run_native, write_so_far, Options, Outcome, Progress,
};

#[derive(clap::Args)]
pub struct Args {
    /// Table 4 cases: a range, a list or both (`1-18`, `2`, `1,2,7`, `1-3,10`).
    #[arg(long, default_value = "1-18")]
    cases: String,
    /// Seeds per case (1 to N, each its own jittered charge).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=1000))]
    seeds: u64,
    #[arg(long, value_enum, default_value = "native")]
    engine: Engine,
    /// Screening time after the release of the bed [s] (the paper: 20 s).
    #[arg(long, default_value_t = 20.0, value_parser = positive)]
    duration: f64,
    /// Fraction of Table 2's charge (1: the paper's 750 g; smaller for trials).
    #[arg(long, default_value_t = 1.0, value_parser = positive)]
    scale: f64,
    /// Seconds of simulated time between two particle dumps.
    #[arg(long, default_value_t = 1.0, value_parser = positive)]
    dump_interval: f64,
    /// Where every run and the summary go; calling again with the same directory resumes.
    #[arg(long, default_value = "campaign")]
    out: std::path::PathBuf,
    /// Worker threads of a native run.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: u32,
    /// MPI ranks of a LIGGGHTS run.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
    np: u32,
    /// Runs at once, each with its own --threads (or --np): on a machine of C cores,
    /// `--jobs C --threads 1` gives more runs per hour than one run on C threads, since a run
    /// with few spheres left gains little from a second thread. Once every run has started,
    /// the native runs still under way share the threads of those that ended.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    jobs: u32,
    /// Seconds of run time between two checkpoints of a native run.
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS", value_parser = non_negative)]
    checkpoint_every: f64,
    /// Set a key of every case's scene (repeatable), as `wetdem screen --set` does, e.g.
    /// `liquid.capillary=young-laplace` (a sensitivity campaign: give it an --out of its own).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<wetdem::dem::scene::Setting>,
    /// Run nothing: write what each native run not finished has recorded up to its last
    /// checkpoint (fraction retained, counts, liquid, their plots) into OUT/so-far/, run by run,
    /// for a look at a campaign under way; its runs stay as they are.
    #[arg(long)]
    so_far: bool,
}

fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{text}` is not a positive number")),
    }
}

pub fn run(args: Args) -> CliResult {
    let plan = Plan {
        cases: parse_cases(&args.cases)?,
        seeds: args.seeds,
        engine: clap::ValueEnum::to_possible_value(&args.engine)
            .expect("every engine has a name")
            .get_name()
            .to_string(),
        duration: args.duration,
        scale: args.scale,
        dump_interval: args.dump_interval,
        settings: args.settings.clone(),
        out: args.out.clone(),
    };
    let runs = plan.runs()?;
    if args.so_far {
        return so_far(&plan, &runs, args.engine);
    }
    std::fs::create_dir_all(&plan.out).map_err(|e| format!("{}: {e}", plan.out.display()))?;
    let finished = runs.iter().filter(|r| r.is_finished()).count();
    eprintln!(
        "campaign: {} runs ({} cases x {} seeds, {}), {finished} finished before; outputs in {}",
        runs.len(),
        plan.cases.len(),
        plan.seeds,
        plan.engine,
        plan.out.display()
    );
    let pending: Vec<usize> = (0..runs.len())
        .filter(|&k| !runs[k].is_finished())
        .collect();
    let slots = Mutex::new(Slots::default());
    let cores = (args.jobs * args.threads) as usize;
    let failed: Mutex<Option<Box<dyn std::error::Error + Send + Sync>>> = Mutex::new(None);
    // Runs done in this call and their run time, for the estimate; the results are written
    // by one run at a time.
    let done = Mutex::new((0usize, 0.0));
    std::thread::scope(|scope| {
        for _ in 0..(args.jobs as usize).min(pending.len()) {
            scope.spawn(|| loop {
                let (k, allowed) = {
                    let mut slots = slots.lock().expect("no run panics");
                    let Some(&k) = pending.get(slots.next) else {
                        break;
                    };
                    if failed.lock().expect("no run panics").is_some() {
                        break;
                    }
                    slots.next += 1;
                    let allowed = Arc::new(AtomicUsize::new(args.threads as usize));
                    slots.under_way.push(Arc::clone(&allowed));
                    (k, allowed)
                };
                let outcome = run_one(&plan, &runs, k, &args, &done, &allowed);
                {
                    let mut slots = slots.lock().expect("no run panics");
                    slots.under_way.retain(|a| !Arc::ptr_eq(a, &allowed));
                    if slots.next >= pending.len() && !slots.under_way.is_empty() {
                        let each = (cores / slots.under_way.len()).max(args.threads as usize);
                        (slots.under_way.iter()).for_each(|a| a.store(each, Ordering::Relaxed));
                    }
                }
                if let Err(e) = outcome {
                    failed.lock().expect("no run panics").get_or_insert(e);
                    break;
                }
            });
        }
    });
    if let Some(e) = failed.into_inner().expect("no run panics") {
        return Err(e);
    }
    if pending.is_empty() {
        plan.write_results(&runs)?;
    }
    eprintln!(
        "campaign: all {} runs finished; in {}: {}, {}/ and {}",
        runs.len(),
        plan.out.display(),
        plan.summary_file().display(),
        plan.figures_dir().display(),
        plan.checks_file().display()
    );
    Ok(())
}

/// `--so-far`: each native run not finished, as far as its last checkpoint.
fn so_far(plan: &Plan, runs: &[RunSpec], engine: Engine) -> CliResult {
    if !matches!(engine, Engine::Native) {
        return Err("--so-far reads native checkpoints; a LIGGGHTS run's dumps so far are read by `wetdem post`".into());
    }
    for spec in runs {
        let into = plan
            .so_far_dir()
            .join(spec.dir.file_name().expect("a run's directory has a name"));
        if spec.is_finished() {
            // What an earlier look wrote of it is superseded by its own outputs.
            if into.exists() {
                std::fs::remove_dir_all(&into).map_err(|e| format!("{}: {e}", into.display()))?;
            }
            eprintln!("{}: finished, in {}", spec.label(), spec.dir.display());
            continue;
        }
        match write_so_far(&spec.scene, &spec.dir, &into)? {
            Some(t) => eprintln!("{}: to t = {t:.4} s, in {}", spec.label(), into.display()),
            None => eprintln!("{}: no checkpoint yet", spec.label()),
        }
    }
    Ok(())
}

/// What the runs at once share: the index of the next pending run to start, and the thread
/// allowances of the runs under way (once every run has started, a run that ends leaves its
/// threads to the others).
#[derive(Default)]
struct Slots {
    next: usize,
    under_way: Vec<Arc<AtomicUsize>>,
}

/// Run `k` of `runs`, its timing, then the campaign's results with it.
fn run_one(
    plan: &Plan,
    runs: &[RunSpec],
    k: usize,
    args: &Args,
    done: &Mutex<(usize, f64)>,
    threads_allowed: &Arc<AtomicUsize>,
) -> CliResult {
    let spec = &runs[k];
    let (done_here, seconds_here) = *done.lock().expect("no run panics");
    let left = runs.len() - k;
    // Runs differ in cost (wet against dry, fine against coarse): a rough figure.
    let estimate = if done_here > 0 {
        let per_run = seconds_here / done_here as f64 / args.jobs as f64;
        format!(", about {:.0} s left", per_run * left as f64)
    } else {
        String::new()
    };
    eprintln!(
        "campaign: run {} of {}: {} ({}){estimate}",
        k + 1,
        runs.len(),
        spec.label(),
        spec.scene.file.title.as_deref().unwrap_or("")
    );
    let scene = spec.dir.join("scene.toml");
    write_atomic(&scene, |w| w.write_all(spec.scene.source.as_bytes()))?;
    let started = Instant::now();
    let timing = match args.engine {
        Engine::Native => {
            let outcome = run_one_native(spec, args, threads_allowed)?;
            let growth = memory_growth(&outcome.memory);
            serde_json::json!({
                "run_seconds": outcome.wall_seconds,
                "peak_memory_bytes": outcome.peak_memory,
                "memory_half_way_bytes": growth.map(|g| g.0),
                "memory_most_after_half_bytes": growth.map(|g| g.1),
            })
        }
        Engine::Liggghts => {
            run_liggghts(&spec.scene, &spec.dir, args.np as usize, true)?;
            serde_json::json!({ "run_seconds": started.elapsed().as_secs_f64() })
        }
    };
    write_atomic(&spec.dir.join(TIMING), |w| {
        serde_json::to_writer_pretty(&mut *w, &timing)?;
        Ok(())
    })?;
    let mut done = done.lock().expect("no run panics");
    done.0 += 1;
    done.1 += started.elapsed().as_secs_f64();
    plan.write_results(runs)?;
    Ok(())
}

/// One native run, from its checkpoint if an earlier call left one.
fn run_one_native(
    spec: &RunSpec,
    args: &Args,
    threads_allowed: &Arc<AtomicUsize>,
) -> Result<Outcome, Box<dyn std::error::Error + Send + Sync>> {
    let opts = Options {
        out: Some(spec.dir.clone()),
        threads: args.threads as usize,
        // Bars of runs at once would overwrite each other: lines, each naming its run.
        progress: if args.jobs > 1 {
            Progress::Lines
        } else {
            Progress::auto()
        },
        checkpoint_every: (args.checkpoint_every > 0.0)
            .then(|| Duration::from_secs_f64(args.checkpoint_every)),
        resume: true,
        label: spec.label(),
        threads_allowed: Some(Arc::clone(threads_allowed)),
    };
    Ok(run_native(&spec.scene, &opts)?)
}
