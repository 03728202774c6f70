//! `wetdem bench`: particle-steps per second of the native engine on the built-in screening
//! scene, dry and moist, on 1 and 2 threads, and the cost of the liquid (wet/dry ratio).

use super::CliResult;
use std::path::PathBuf;
use std::time::Instant;
use wetdem::dem::engine::EngineError;
use wetdem::dem::scene::{Scene, BUILTIN, BUILTIN_NAME};

#[derive(clap::Args)]
pub struct Args {
    /// Simulated time before timing starts [s]: the charge on the vibrating screen.
    #[arg(long, default_value_t = 0.2)]
    warmup: f64,
    /// Timed steps per configuration.
    #[arg(long, default_value_t = 20000)]
    steps: u64,
    /// Also write the figures as CSV to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
}

struct Figure {
    liquid: &'static str,
    threads: usize,
    particles: usize,
    rate: f64,
}

pub fn run(args: Args) -> CliResult {
    if args.warmup.is_nan() || args.warmup < 0.0 || args.steps == 0 {
        return Err("--warmup must be >= 0 and --steps > 0".into());
    }
    let mut figures = Vec::new();
    for (liquid, text) in [
        ("dry", BUILTIN.replace("percent = 5.0", "percent = 0.0")),
        ("wet", BUILTIN.to_string()),
    ] {
        let scene = Scene::parse(&text, BUILTIN_NAME)?;
        let mut engine = scene.engine(2)?;
        while engine.time < args.warmup {
            engine.advance()?;
        }
        for threads in [1, 2] {
            engine.set_threads(threads)?;
            let started = Instant::now();
            let particle_steps = engine.on_pool(|engine| {
                let mut particle_steps = 0u64;
                for _ in 0..args.steps {
                    particle_steps += engine.particles.len() as u64;
                    engine.advance()?;
                }
                Ok::<u64, EngineError>(particle_steps)
            })?;
            let rate = particle_steps as f64 / started.elapsed().as_secs_f64();
            eprintln!(
                "bench: {liquid}, {threads} thread(s): {} particles, {rate:.3e} particle-steps/s",
                engine.particles.len()
            );
            figures.push(Figure {
                liquid,
                threads,
                particles: engine.particles.len(),
                rate,
            });
        }
    }
    println!(
        "native engine, built-in scene after {} s, {} steps each",
        args.warmup, args.steps
    );
    println!(
        "{:<6} {:>7} {:>9} {:>18}",
        "liquid", "threads", "particles", "particle-steps/s"
    );
    for f in &figures {
        println!(
            "{:<6} {:>7} {:>9} {:>18.4e}",
            f.liquid, f.threads, f.particles, f.rate
        );
    }
    let rate = |liquid: &str, threads: usize| {
        figures
            .iter()
            .find(|f| f.liquid == liquid && f.threads == threads)
            .map_or(f64::NAN, |f| f.rate)
    };
    for threads in [1, 2] {
        println!(
            "wet/dry cost ratio, {threads} thread(s): {:.2}",
            rate("dry", threads) / rate("wet", threads)
        );
    }
    for liquid in ["dry", "wet"] {
        println!(
            "{liquid}: 2-thread speed-up {:.2}",
            rate(liquid, 2) / rate(liquid, 1)
        );
    }
    if let Some(path) = &args.csv {
        let rows = figures.iter().map(|f| {
            vec![
                f.liquid.to_string(),
                f.threads.to_string(),
                f.particles.to_string(),
                format!("{}", f.rate),
            ]
        });
        wetdem::output::write_csv(
            path,
            &["liquid", "threads", "particles", "particle_steps_per_s"],
            rows,
        )?;
    }
    Ok(())
}
