//! The campaign's figures, as the paper draws its screening results: Y(t) of the dry cases
//! (its Fig. 10), dry against wet for each configuration (Fig. 12), and the small and near-mesh
//! classes (Fig. 13), each curve the mean over the seeds with the seed-to-seed standard
//! deviation, times from the release of the bed. One CSV (long format: series, time, mean,
//! standard deviation, seeds) and one PNG per figure; and where the liquid is at the end of each
//! moist case (Fig. 14).

use super::results::{band, Band, CaseRuns};
use super::{liquid_groups, CampaignError, RunSpec, LIQUID_GROUPS};
use crate::output::write_csv;
use crate::plot::{bar_chart, line_chart, Bars, Chart, Series};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What sets a configuration apart (Fig. 12 draws one per configuration).
fn configuration(spec: &RunSpec) -> String {
    let f = &spec.scene.file;
    let d: Vec<String> = f
        .particles
        .class
        .iter()
        .map(|c| format!("{}", c.diameter * 1e3))
        .collect();
    format!(
        "{} {} mm, a = {} mm, A = {} mm",
        f.particles.material,
        d.join("-"),
        f.apparatus.geometry.aperture * 1e3,
        (f.motion.amplitude[2] / 0.9e-3 * 1e3).round() / 1e3
    )
}

fn file_stem(title: &str) -> String {
    title
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .split('_')
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join("_")
}

fn write_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    bands: &[Band],
) -> Result<Vec<PathBuf>, CampaignError> {
    let csv = dir.join(format!("{stem}.csv"));
    let rows = bands.iter().flat_map(|b| {
        (0..b.times.len()).map(move |k| {
            vec![
                b.label.clone(),
                format!("{}", b.times[k]),
                format!("{}", b.mean[k]),
                format!("{}", b.std[k]),
                b.seeds.to_string(),
            ]
        })
    });
    write_csv(
        &csv,
        &["series", "t_after_release_s", "mean", "std", "seeds"],
        rows,
    )?;
    let series: Vec<Series> = bands
        .iter()
        .map(|b| {
            let mean = b
                .times
                .iter()
                .copied()
                .zip(b.mean.iter().copied())
                .collect();
            Series::band(
                format!("{} ({} seeds)", b.label, b.seeds),
                mean,
                b.std.clone(),
            )
        })
        .collect();
    let png = dir.join(format!("{stem}.png"));
    let chart = Chart {
        title: title.into(),
        x_label: "t after the release [s]".into(),
        y_label: "fraction retained Y [-]".into(),
    };
    line_chart(&png, &chart, &series).map_err(|e| CampaignError::Run {
        path: png.clone(),
        message: e.to_string(),
    })?;
    Ok(vec![csv, png])
}

/// Writes the figures of the finished runs, by case, into `dir`; returns the files written.
pub fn write(dir: &Path, cases: &BTreeMap<usize, CaseRuns>) -> Result<Vec<PathBuf>, CampaignError> {
    let mut files = Vec::new();
    let label = |c: &CaseRuns| {
        format!(
            "case {} (M = {} %)",
            c.spec.case,
            c.spec.scene.moisture_percent()
        )
    };
    let dry: Vec<Band> = cases
        .values()
        .filter(|c| c.spec.scene.moisture_percent() == 0.0)
        .filter_map(|c| {
            band(
                c,
                "Y",
                format!("case {}: {}", c.spec.case, configuration(c.spec)),
            )
        })
        .collect();
    if !dry.is_empty() {
        files.extend(write_figure(dir, "fig10_dry", "Dry cases (Fig. 10)", &dry)?);
    }
    let mut configurations: BTreeMap<String, Vec<&CaseRuns>> = BTreeMap::new();
    for c in cases.values() {
        configurations
            .entry(configuration(c.spec))
            .or_default()
            .push(c);
    }
    for (name, members) in &configurations {
        let stem = file_stem(name);
        let total: Vec<Band> = members
            .iter()
            .filter_map(|c| band(c, "Y", label(c)))
            .collect();
        files.extend(write_figure(
            dir,
            &format!("fig12_{stem}"),
            &format!("Dry and wet: {name} (Fig. 12)"),
            &total,
        )?);
        let classes: Vec<Band> = members
            .iter()
            .flat_map(|c| {
                ["small", "near-mesh"]
                    .into_iter()
                    .filter_map(|k| band(c, &format!("Y {k}"), format!("{k}, {}", label(c))))
            })
            .collect();
        files.extend(write_figure(
            dir,
            &format!("fig13_{stem}"),
            &format!("Small and near-mesh classes: {name} (Fig. 13)"),
            &classes,
        )?);
    }
    files.extend(write_liquid_figure(dir, cases)?);
    Ok(files)
}

/// Fig. 14: where the liquid is at the end of each moist case, in the paper's three groups,
/// the mean over its seeds with one standard deviation.
fn write_liquid_figure(
    dir: &Path,
    cases: &BTreeMap<usize, CaseRuns>,
) -> Result<Vec<PathBuf>, CampaignError> {
    let mut names = Vec::new();
    let mut stats: Vec<[(f64, f64, usize); 3]> = Vec::new();
    for (case, runs) in cases {
        let seeds: Vec<[f64; 3]> = runs
            .curves
            .iter()
            .map(|c| liquid_groups(&c.dir))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .flatten()
            .collect();
        if seeds.is_empty() {
            continue;
        }
        let n = seeds.len() as f64;
        names.push(format!("case {case}"));
        stats.push(std::array::from_fn(|g| {
            let mean = seeds.iter().map(|s| s[g]).sum::<f64>() / n;
            let var = seeds.iter().map(|s| (s[g] - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
            (mean, var.sqrt(), seeds.len())
        }));
    }
    if names.is_empty() {
        return Ok(Vec::new());
    }
    let csv = dir.join("fig14_liquid.csv");
    let rows = names.iter().zip(&stats).flat_map(|(name, groups)| {
        groups
            .iter()
            .zip(LIQUID_GROUPS)
            .map(move |(&(mean, std, seeds), group)| {
                vec![
                    name.clone(),
                    group.to_string(),
                    format!("{mean}"),
                    format!("{std}"),
                    seeds.to_string(),
                ]
            })
    });
    write_csv(&csv, &["case", "group", "mean", "std", "seeds"], rows)?;
    let bars: Vec<Bars> = (0..3)
        .map(|g| Bars {
            label: LIQUID_GROUPS[g].to_string(),
            values: stats.iter().map(|s| s[g].0).collect(),
            errors: stats.iter().map(|s| s[g].1).collect(),
        })
        .collect();
    let png = dir.join("fig14_liquid.png");
    let chart = Chart {
        title: "Liquid at the end, bridges split as if they ruptured (Fig. 14)".into(),
        x_label: "moist cases".into(),
        y_label: "fraction of the liquid [-]".into(),
    };
    bar_chart(&png, &chart, &names, &bars).map_err(|e| CampaignError::Run {
        path: png.clone(),
        message: e.to_string(),
    })?;
    Ok(vec![csv, png])
}
