//! The files `wetdem post` writes into its output directory (all atomically):
//!
//! - `fraction_retained.csv`: `time, step, Y`, then `Y <class>` per size class and `Y undersize`;
//! - `counts.csv`: per step and class, the number of particles retained and passed;
//! - `liquid.csv`: per step, the liquid on particles above the bin (coarse on the screen), on
//!   particles in the bin (fines passed), and on each wall of the mesh dumps; in kg when the
//!   settings give a liquid density (the dumps' volumes times it), else in the dumps' unit;
//! - `fraction_retained.png`, `liquid.png`;
//! - `summary.json`: the settings, the classes with their initial mass and final Y, t50, t90,
//!   final Y. [`crate::compare`] reads the CSV and this file back.

use super::analysis::{Bin, Characteristics, ClassKey, Curve, Mass, Run, Settings, Tally};
use crate::plot::{line_chart, Chart, Series};
use serde::Serialize;
use std::io::{self, Write};
use std::path::Path;
use wetdem_core::output::{remove_partials, write_atomic, write_csv};

pub const RETAINED_CSV: &str = "fraction_retained.csv";
pub const SUMMARY_JSON: &str = "summary.json";
/// Every file [`write()`] writes (the liquid plot only when there is liquid).
pub const FILES: [&str; 6] = [
    RETAINED_CSV,
    "counts.csv",
    "liquid.csv",
    "fraction_retained.png",
    "liquid.png",
    SUMMARY_JSON,
];

#[derive(Serialize)]
struct ClassSummary {
    label: String,
    initial_mass: f64,
    initial_count: u64,
    final_y: f64,
}

#[derive(Serialize)]
struct Summary<'a> {
    files: usize,
    snapshots: usize,
    first_step: u64,
    last_step: u64,
    time_unit: &'a str,
    timestep: Option<f64>,
    bin: String,
    mass: String,
    liquid_columns: &'a [String],
    liquid_density: Option<f64>,
    undersize: String,
    characteristics: Characteristics,
    classes: Vec<ClassSummary>,
    walls: Vec<&'a str>,
}

fn number(v: f64) -> String {
    format!("{v:e}")
}

fn other(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(e.to_string())
}

/// Writes every output of a post-processed run into `dir`.
pub fn write(dir: &Path, settings: &Settings, run: &Run) -> io::Result<Characteristics> {
    // What an earlier writer killed here left.
    remove_partials(dir)?;
    let curves = Curves::of(settings, run);
    write_retained(dir, run, &curves)?;
    write_counts(dir, run, &curves)?;
    write_liquid(dir, settings, run)?;
    plot_retained(dir, &curves)?;
    if !settings.liquid.columns.is_empty() || !run.walls.is_empty() {
        plot_liquid(dir, settings, run, curves.time_unit)?;
    }
    write_summary(dir, settings, run, &curves)
}

/// The run's fraction retained, in total, per class and of the undersize.
struct Curves {
    keys: Vec<ClassKey>,
    labels: Vec<String>,
    total: Curve,
    per_class: Vec<Curve>,
    undersize: Curve,
    time_unit: &'static str,
}

impl Curves {
    fn of(settings: &Settings, run: &Run) -> Curves {
        let keys = run.class_keys();
        Curves {
            labels: keys.iter().map(|k| k.label(&settings.classes)).collect(),
            total: run.retained(settings),
            per_class: keys
                .iter()
                .map(|&k| run.retained_class(settings, k))
                .collect(),
            undersize: run.retained_undersize(settings),
            time_unit: if settings.timestep.is_some() {
                "s"
            } else {
                "step"
            },
            keys,
        }
    }
}

fn write_retained(dir: &Path, run: &Run, c: &Curves) -> io::Result<()> {
    let mut header = vec!["time".to_string(), "step".to_string(), "Y".to_string()];
    header.extend(c.labels.iter().map(|l| format!("Y {l}")));
    header.push("Y undersize".into());
    let rows = run.tallies.iter().enumerate().map(|(i, t)| {
        let mut row = vec![
            number(c.total[i].0),
            t.step.to_string(),
            number(c.total[i].1),
        ];
        row.extend(c.per_class.iter().map(|curve| number(curve[i].1)));
        row.push(number(c.undersize[i].1));
        row
    });
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&dir.join(RETAINED_CSV), &h, rows)
}

fn write_counts(dir: &Path, run: &Run, c: &Curves) -> io::Result<()> {
    let mut header = vec!["step".to_string()];
    for l in &c.labels {
        header.push(format!("retained {l}"));
        header.push(format!("passed {l}"));
    }
    let rows = run.tallies.iter().map(|t| {
        let mut row = vec![t.step.to_string()];
        for k in &c.keys {
            let s = t.classes.get(k).copied().unwrap_or_default();
            row.push(s.retained.count.to_string());
            row.push(s.passed.count.to_string());
        }
        row
    });
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&dir.join("counts.csv"), &h, rows)
}

/// The liquid on particles above the bin and in it at a tally.
fn particle_liquid(t: &Tally) -> (f64, f64) {
    let above: f64 = t.classes.values().map(|s| s.retained.liquid).sum();
    let below: f64 = t.classes.values().map(|s| s.passed.liquid).sum();
    (above, below)
}

fn write_liquid(dir: &Path, settings: &Settings, run: &Run) -> io::Result<()> {
    let mut header = vec![
        "time".to_string(),
        "step".to_string(),
        "particles above bin".to_string(),
        "particles in bin".to_string(),
    ];
    header.extend(run.walls.keys().map(|w| format!("wall {w}")));
    let rows = run.tallies.iter().map(|t| {
        let (above, below) = particle_liquid(t);
        let mut row = vec![
            number(run.time(settings, t.step)),
            t.step.to_string(),
            number(above),
            number(below),
        ];
        row.extend(run.walls.values().map(|w| {
            w.get(&t.step)
                .map_or(String::new(), |v| number(v * settings.wall_factor()))
        }));
        row
    });
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&dir.join("liquid.csv"), &h, rows)
}

fn plot_retained(dir: &Path, c: &Curves) -> io::Result<()> {
    let mut series = vec![Series::line("all", c.total.clone())];
    if c.keys.len() > 1 {
        series.extend(
            c.labels
                .iter()
                .zip(&c.per_class)
                .map(|(l, curve)| Series::line(l.clone(), curve.clone())),
        );
    }
    let chart = Chart {
        title: "Fraction retained".into(),
        x_label: format!("time [{}]", c.time_unit),
        y_label: "Y [-]".into(),
    };
    line_chart(&dir.join("fraction_retained.png"), &chart, &series).map_err(other)
}

fn plot_liquid(dir: &Path, settings: &Settings, run: &Run, time_unit: &str) -> io::Result<()> {
    let time = |s: u64| run.time(settings, s);
    let mut series = vec![
        Series::line(
            "particles above bin",
            run.tallies
                .iter()
                .map(|t| (time(t.step), particle_liquid(t).0))
                .collect(),
        ),
        Series::line(
            "particles in bin",
            run.tallies
                .iter()
                .map(|t| (time(t.step), particle_liquid(t).1))
                .collect(),
        ),
    ];
    series.extend(run.walls.iter().map(|(name, w)| {
        Series::line(
            format!("wall {name}"),
            w.iter()
                .map(|(s, v)| (time(*s), v * settings.wall_factor()))
                .collect(),
        )
    }));
    let y_label = if settings.liquid.density.is_some() {
        "liquid mass [kg]"
    } else {
        "liquid"
    };
    let chart = Chart {
        title: "Liquid distribution".into(),
        x_label: format!("time [{time_unit}]"),
        y_label: y_label.into(),
    };
    line_chart(&dir.join("liquid.png"), &chart, &series).map_err(other)
}

fn write_summary(
    dir: &Path,
    settings: &Settings,
    run: &Run,
    c: &Curves,
) -> io::Result<Characteristics> {
    let characteristics = run.characteristics(settings);
    let first = &run.tallies[0];
    let summary = Summary {
        files: run.files,
        snapshots: run.tallies.len(),
        first_step: first.step,
        last_step: run.tallies.last().map_or(first.step, |t| t.step),
        time_unit: c.time_unit,
        timestep: settings.timestep,
        bin: match &settings.bin {
            Bin::Below { axis, level } => format!("{} < {level}", ["x", "y", "z"][*axis]),
            Bin::Flag(c) => format!("{c} != 0"),
        },
        mass: match &settings.mass {
            Mass::Column(c) => format!("column {c}"),
            Mass::Density(rho) => format!("spheres of density {rho}"),
        },
        liquid_columns: &settings.liquid.columns,
        liquid_density: settings.liquid.density,
        undersize: settings
            .aperture
            .map_or("all particles".into(), |a| format!("diameter < {a}")),
        characteristics: characteristics.clone(),
        classes: c
            .keys
            .iter()
            .zip(&c.labels)
            .zip(&c.per_class)
            .map(|((k, label), curve)| {
                let s = first.classes.get(k).copied().unwrap_or_default();
                ClassSummary {
                    label: label.clone(),
                    initial_mass: s.retained.mass(),
                    initial_count: s.retained.count,
                    final_y: curve.last().map_or(f64::NAN, |p| p.1),
                }
            })
            .collect(),
        walls: run.walls.keys().map(String::as_str).collect(),
    };
    write_atomic(&dir.join(SUMMARY_JSON), |w| {
        serde_json::to_writer_pretty(&mut *w, &summary).map_err(other)?;
        w.write_all(b"\n")
    })?;
    Ok(characteristics)
}
