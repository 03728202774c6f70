//! A campaign's finished runs per case, and each case's curves as seed bands on times after
//! the release of the bed: what the figures draw and the paper's checks judge.

use super::{CampaignError, RunSpec};
use crate::post::compare::{interpolate, load, RunCurves};
use std::collections::BTreeMap;

/// A case's seeds: its finished runs' curves.
pub struct CaseRuns<'a> {
    pub spec: &'a RunSpec,
    pub curves: Vec<RunCurves>,
}

/// One curve of one case over its seeds, on the first seed's times within the span all cover.
#[derive(Clone, Debug)]
pub struct Band {
    pub label: String,
    pub times: Vec<f64>,
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
    pub seeds: usize,
}

pub fn band(case: &CaseRuns, curve: &str, label: String) -> Option<Band> {
    let curves: Vec<&Vec<(f64, f64)>> = case
        .curves
        .iter()
        .filter_map(|r| r.curves.get(curve))
        .collect();
    let first = curves.first()?;
    let end = curves
        .iter()
        .filter_map(|c| c.last().map(|p| p.0))
        .fold(f64::MAX, f64::min);
    let release = case.spec.scene.file.run.release;
    let (mut times, mut mean, mut std) = (Vec::new(), Vec::new(), Vec::new());
    for &(t, _) in first.iter().filter(|p| p.0 >= release && p.0 <= end) {
        let ys: Vec<f64> = curves.iter().map(|c| interpolate(c, t)).collect();
        let n = ys.len() as f64;
        let m = ys.iter().sum::<f64>() / n;
        let s = if ys.len() > 1 {
            (ys.iter().map(|y| (y - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        times.push(t - release);
        mean.push(m);
        std.push(s);
    }
    Some(Band {
        label,
        times,
        mean,
        std,
        seeds: curves.len(),
    })
}

/// The finished runs of `runs`, by case.
pub fn load_cases(runs: &[RunSpec]) -> Result<BTreeMap<usize, CaseRuns<'_>>, CampaignError> {
    let mut cases: BTreeMap<usize, CaseRuns> = BTreeMap::new();
    for spec in runs.iter().filter(|r| r.is_finished()) {
        let curves = load(&spec.dir).map_err(|e| CampaignError::Run {
            path: spec.dir.clone(),
            message: e.message,
        })?;
        cases
            .entry(spec.case)
            .or_insert_with(|| CaseRuns {
                spec,
                curves: Vec::new(),
            })
            .curves
            .push(curves);
    }
    Ok(cases)
}
