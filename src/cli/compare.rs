//! `wetdem compare`: the difference between two post-processed runs, or between two groups of
//! runs (seeds) by their bands.

use super::CliResult;
use std::io::Write;
use std::path::PathBuf;
use wetdem::dem::scene::Scene;
use wetdem::output::{write_atomic, write_csv};
use wetdem::plot::{line_chart, Chart, Series};
use wetdem::post::compare::{compare, load, RunCurves};
use wetdem::post::ensemble::compare_groups;

#[derive(clap::Args)]
#[command(
    override_usage = "wetdem compare RUN_A RUN_B [--out DIR]\n       wetdem compare RUN_A1 RUN_A2 ... --against RUN_B1 RUN_B2 ... [--out DIR]"
)]
pub struct Args {
    /// Output directories of runs (`wetdem post` or `wetdem screen`): two runs, or with
    /// --against the first group (seeds of one engine or setting).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// The second group: the groups are compared by their means against their seed-to-seed
    /// spread.
    #[arg(long, num_args = 1.., value_name = "RUN")]
    against: Vec<PathBuf>,
    /// Where to write compare.png, compare.csv and compare.json (ensemble.* for groups).
    #[arg(long, default_value = "out/compare")]
    out: PathBuf,
    /// Count each run's time from its own release of the bed (`run.release` of the
    /// `scene.toml` in its directory), so that runs released at different times compare.
    #[arg(long)]
    from_release: bool,
}

/// The plot and the JSON of a comparison, `STEM.png` and `STEM.json` in `out`, and its table on
/// stdout.
fn finish(
    out: &std::path::Path,
    stem: &str,
    chart: &Chart,
    series: &[Series],
    result: &impl serde::Serialize,
    table: String,
) -> CliResult {
    line_chart(&out.join(format!("{stem}.png")), chart, series)?;
    write_atomic(&out.join(format!("{stem}.json")), |w| {
        serde_json::to_writer_pretty(&mut *w, result).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })?;
    print!("{table}");
    Ok(())
}

/// A run's curves, with its times from its release when `from_release`.
fn load_run(dir: &std::path::Path, from_release: bool) -> Result<RunCurves, String> {
    let run = load(dir).map_err(|e| e.to_string())?;
    if !from_release {
        return Ok(run);
    }
    if run.time_unit != "s" {
        return Err(format!(
            "{}: --from-release needs times in seconds, this run's are in `{}`",
            dir.display(),
            run.time_unit
        ));
    }
    let scene_file = dir.join("scene.toml");
    let scene = Scene::load(&scene_file)
        .map_err(|e| format!("{e} (--from-release reads the release from the run's scene)"))?;
    Ok(run.from_origin(scene.file.run.release))
}

fn load_all(dirs: &[PathBuf], from_release: bool) -> Result<Vec<RunCurves>, String> {
    dirs.iter().map(|d| load_run(d, from_release)).collect()
}

fn time_label(from_release: bool, unit: &str) -> String {
    if from_release {
        format!("time after the release [{unit}]")
    } else {
        format!("time [{unit}]")
    }
}

/// Two groups: their mean curves and bands, and whether they agree within the spread.
fn groups(args: &Args) -> CliResult {
    let a = load_all(&args.runs, args.from_release)?;
    let b = load_all(&args.against, args.from_release)?;
    let e = compare_groups(&a, &b)?;
    let fmt = |v: f64| format!("{v:e}");
    let mut header = vec!["time".to_string()];
    for band in &e.bands {
        for what in ["mean A", "std A", "mean B", "std B"] {
            header.push(format!("{} {what}", band.curve));
        }
    }
    let times = &e.bands[0].times;
    let rows = (0..times.len()).map(|k| {
        let mut row = vec![fmt(times[k])];
        for band in &e.bands {
            let at = |v: &[f64]| {
                band.times
                    .iter()
                    .position(|t| *t == times[k])
                    .map_or(String::new(), |i| fmt(v[i]))
            };
            row.extend([
                at(&band.mean[0]),
                at(&band.std[0]),
                at(&band.mean[1]),
                at(&band.std[1]),
            ]);
        }
        row
    });
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&args.out.join("ensemble.csv"), &h, rows)?;
    let mut series = Vec::new();
    let total = e
        .bands
        .iter()
        .find(|b| b.curve == "Y")
        .unwrap_or(&e.bands[0]);
    for (g, name) in ["A", "B"].iter().enumerate() {
        let mean = total
            .times
            .iter()
            .copied()
            .zip(total.mean[g].iter().copied())
            .collect();
        series.push(Series::band(
            format!("{name}: mean {} and one std", total.curve),
            mean,
            total.std[g].clone(),
        ));
    }
    let chart = Chart {
        title: "Fraction retained: seed bands of A and B".into(),
        x_label: time_label(args.from_release, &e.time_unit),
        y_label: "Y [-]".into(),
    };
    finish(&args.out, "ensemble", &chart, &series, &e, e.table())
}

pub fn run(args: Args) -> CliResult {
    if !args.against.is_empty() {
        return groups(&args);
    }
    let [run_a, run_b] = args.runs.as_slice() else {
        return Err(format!(
            "give two runs, or groups with --against (got {} run(s))",
            args.runs.len()
        )
        .into());
    };
    let a = load_run(run_a, args.from_release)?;
    let b = load_run(run_b, args.from_release)?;
    let c = compare(&a, &b)?;
    let fmt = |v: f64| format!("{v:e}");
    write_csv(
        &args.out.join("compare.csv"),
        &["time", "Y A", "Y B", "Y B - Y A"],
        c.samples
            .iter()
            .map(|&(t, ya, yb)| [fmt(t), fmt(ya), fmt(yb), fmt(yb - ya)]),
    )?;
    let mut series = Vec::new();
    for (name, run) in [("A", &a), ("B", &b)] {
        for (curve, points) in &run.curves {
            if c.curves.iter().any(|d| &d.curve == curve) {
                series.push(Series::line(format!("{name}: {curve}"), points.clone()));
            }
        }
    }
    let chart = Chart {
        title: "Fraction retained: A and B".into(),
        x_label: time_label(args.from_release, &c.time_unit),
        y_label: "Y [-]".into(),
    };
    finish(&args.out, "compare", &chart, &series, &c, c.table())
}
