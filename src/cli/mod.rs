//! The `wetdem` command: one binary, one file per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bench;
mod bridge;
mod campaign;
mod compare;
mod liggghts;
mod post;
mod screen;
mod validate;

/// What every subcommand returns: errors carry their own context (file, line, field).
pub type CliResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

#[derive(Parser)]
#[command(
    name = "wetdem",
    version,
    about = "Liquid bridges for DEM simulations of moist screening"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// A moist batch screening run (the main job); the default scene is built in.
    Screen(screen::Args),
    /// Table 4's cases by seeds, resumable, with one summary row per run.
    Campaign(campaign::Args),
    /// Run a LIGGGHTS input script with the liquid-bridge fix available.
    Liggghts(liggghts::Args),
    /// Fraction retained, liquid distribution and plots from dumps.
    Post(post::Args),
    /// The difference between two runs.
    Compare(compare::Args),
    /// Single-bridge force-gap curves, rupture gaps and transfer ratios.
    Bridge(bridge::Args),
    /// The validation suite; writes validation/report.md.
    Validate(validate::Args),
    /// Run time against error.
    Bench(bench::Args),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Screen(a) => screen::run(a),
        Command::Campaign(a) => campaign::run(a),
        Command::Liggghts(a) => liggghts::run(a),
        Command::Post(a) => post::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Bridge(a) => bridge::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wetdem: error: {e}");
            ExitCode::FAILURE
        }
    }
}
