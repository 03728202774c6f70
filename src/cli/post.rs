//! `wetdem post`: fraction retained, liquid distribution and characteristic numbers from dumps.

use super::CliResult;
use std::path::PathBuf;
use wetdem::post::analysis::{self, Bin, Classes, LiquidColumns, Mass, Settings};
use wetdem::post::{report, source};

#[derive(clap::Args)]
#[command(
    after_help = "Files: dump custom text (plain or .gz), legacy VTK .vtk (5.1 and 4.x), XML .vtp/.vtu \
(ASCII or binary, zlib) and parallel .pvtp/.pvtu; directories are expanded. VTK files take their \
timestep from the last digits of their name, as LIGGGHTS writes dump*.vtk. Mesh dumps (dump mesh/vtk) \
give per-wall liquid with --wall-liquid; each wall is one file series (e.g. floor*.vtk)."
)]
pub struct Args {
    /// Dump files or directories of dumps.
    #[arg(required = true)]
    dumps: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out/post")]
    out: PathBuf,
    /// The collecting bin is where the coordinate (--bin-axis) is below this level.
    #[arg(
        long,
        value_name = "LEVEL",
        allow_negative_numbers = true,
        conflicts_with = "bin_flag",
        required_unless_present = "bin_flag"
    )]
    bin_below: Option<f64>,
    /// Axis of --bin-below.
    #[arg(long, default_value = "z", value_parser = ["x", "y", "z"])]
    bin_axis: String,
    /// The collecting bin is where this column is non-zero (e.g. v_inbin).
    #[arg(long, value_name = "COLUMN")]
    bin_flag: Option<String>,
    /// Column with each particle's mass.
    #[arg(long, default_value = "mass", value_name = "COLUMN")]
    mass_column: String,
    /// Instead of a mass column: spheres of the dumped radius and this density [kg/m3].
    #[arg(long, value_name = "RHO", conflicts_with = "mass_column")]
    density: Option<f64>,
    /// Column of each particle's liquid (repeatable: film, bridge shares as if ruptured, ...).
    #[arg(long = "liquid", value_name = "COLUMN")]
    liquid: Vec<String>,
    /// The liquid columns are volumes of a liquid of this density [kg/m3] (else masses [kg]).
    #[arg(long, value_name = "RHO")]
    liquid_density: Option<f64>,
    /// Size classes: by `type`, by `radius` (distinct values, or --radius-edges), or `none`.
    #[arg(long, default_value = "type", value_parser = ["type", "radius", "none"])]
    classes: String,
    /// Names of the type classes, type 1 first, comma-separated (with --classes type).
    #[arg(long, value_delimiter = ',', value_name = "NAME1,NAME2,...")]
    class_names: Option<Vec<String>>,
    /// Radius class boundaries, ascending, comma-separated (with --classes radius).
    #[arg(long, value_delimiter = ',', value_name = "R1,R2,...")]
    radius_edges: Option<Vec<f64>>,
    /// Screen aperture: particles of smaller diameter are the undersize (t50, t90).
    #[arg(long, value_name = "A")]
    aperture: Option<f64>,
    /// Cell array of mesh dumps summed per wall as its liquid.
    #[arg(long, value_name = "ARRAY")]
    wall_liquid: Option<String>,
    /// A wall inside the collecting bin (repeatable): its liquid has passed; every other
    /// wall's liquid counts as retained in Y (eq. 44).
    #[arg(long, value_name = "NAME")]
    bin_wall: Vec<String>,
    /// Seconds per timestep; times are in steps without it.
    #[arg(long, value_name = "DT")]
    timestep: Option<f64>,
    /// Reader threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn positive(name: &str, v: Option<f64>) -> Result<(), String> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => {
            Err(format!("--{name} must be a positive number, got {x}"))
        }
        _ => Ok(()),
    }
}

pub fn settings(args: &Args) -> Result<Settings, String> {
    positive("density", args.density)?;
    positive("liquid-density", args.liquid_density)?;
    positive("aperture", args.aperture)?;
    positive("timestep", args.timestep)?;
    let bin = match (&args.bin_flag, args.bin_below) {
        (Some(c), _) => Bin::Flag(c.clone()),
        (None, Some(level)) => Bin::Below {
            axis: ["x", "y", "z"]
                .iter()
                .position(|a| *a == args.bin_axis)
                .unwrap_or(2),
            level,
        },
        (None, None) => {
            return Err(
                "say where the collecting bin is: --bin-below LEVEL or --bin-flag COLUMN".into(),
            )
        }
    };
    let classes = match args.classes.as_str() {
        "radius" => {
            if let Some(e) = &args.radius_edges {
                if e.is_empty()
                    || e.windows(2).any(|w| w[0] >= w[1])
                    || e.iter().any(|x| !x.is_finite())
                {
                    return Err("--radius-edges must be finite and strictly ascending".into());
                }
            }
            Classes::Radius {
                edges: args.radius_edges.clone(),
            }
        }
        "none" => Classes::None,
        _ => Classes::Type {
            names: args.class_names.clone().unwrap_or_default(),
        },
    };
    if args.class_names.is_some() && args.classes != "type" {
        return Err("--class-names needs --classes type".into());
    }
    if args.radius_edges.is_some() && args.classes != "radius" {
        return Err("--radius-edges needs --classes radius".into());
    }
    if args.liquid_density.is_some() && args.liquid.is_empty() {
        return Err("--liquid-density needs at least one --liquid COLUMN".into());
    }
    Ok(Settings {
        bin,
        mass: args
            .density
            .map_or_else(|| Mass::Column(args.mass_column.clone()), Mass::Density),
        liquid: LiquidColumns {
            columns: args.liquid.clone(),
            density: args.liquid_density,
        },
        classes,
        aperture: args.aperture,
        wall_liquid: args.wall_liquid.clone(),
        bin_walls: args.bin_wall.clone(),
        timestep: args.timestep,
    })
}

/// A bar with rate and time left on a terminal; otherwise a plain line per tenth of the files.
fn progress(total: usize) -> impl Fn() + Sync {
    use std::io::IsTerminal;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let terminal = std::io::stderr().is_terminal();
    let bar = indicatif::ProgressBar::new(total as u64);
    if terminal {
        let style = indicatif::ProgressStyle::with_template(
            "reading dumps {bar:40} {pos}/{len} files, {per_sec}, {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        bar.set_style(style);
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
        eprintln!("wetdem post: reading {total} files");
    }
    let done = AtomicUsize::new(0);
    move || {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        bar.inc(1);
        if !terminal && (n * 10 / total.max(1) > (n - 1) * 10 / total.max(1)) {
            eprintln!("wetdem post: read {n}/{total} files");
        }
        if n == total {
            bar.finish_and_clear();
        }
    }
}

pub fn run(args: Args) -> CliResult {
    let settings = settings(&args)?;
    let files = source::collect(&args.dumps)?;
    if files.is_empty() {
        return Err("no dump files among the inputs".into());
    }
    let run =
        analysis::analyse_with_progress(&settings, &files, args.threads, &progress(files.len()))?;
    if let Some(name) = settings
        .bin_walls
        .iter()
        .find(|name| !run.walls.contains_key(*name))
    {
        let known = if run.walls.is_empty() {
            "no mesh dumps among the inputs".to_string()
        } else {
            let names: Vec<&str> = run.walls.keys().map(String::as_str).collect();
            format!("the mesh dumps' walls: {}", names.join(", "))
        };
        return Err(format!("--bin-wall `{name}`: no wall of that name ({known})").into());
    }
    let c = report::write(&args.out, &settings, &run)
        .map_err(|e| format!("cannot write the outputs: {e}"))?;
    let f = |v: Option<f64>| v.map_or("not reached".to_string(), |v| format!("{v:.6e}"));
    println!(
        "snapshots {}  final Y {:.6}  t50 {}  t90 {}  -> {}",
        run.tallies.len(),
        c.final_y,
        f(c.t50),
        f(c.t90),
        args.out.display()
    );
    Ok(())
}
