//! Two groups of runs compared by their seed bands. Screening is chaotic: two runs that differ in
//! the last bit diverge, so two engines (or two settings) are compared through several seeds
//! each: the difference of the groups' mean curves against the seed-to-seed spread.
//!
//! On the first run's sample times within the span every run covers (each curve interpolated
//! linearly), per curve: the mean and sample standard deviation of each group, the difference of
//! the means, and the pooled spread s(t) = sqrt((s_A^2 + s_B^2) / 2). The groups agree on a curve
//! when the largest |dY| stays within the largest spread and the RMS |dY| within the RMS spread.

use super::compare::{interpolate, CompareError, RunCurves};
use serde::Serialize;

/// One curve of both groups on the common times.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub curve: String,
    pub times: Vec<f64>,
    pub mean: [Vec<f64>; 2],
    pub std: [Vec<f64>; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandDifference {
    pub curve: String,
    /// max |mean_B - mean_A| and where it occurs.
    pub max_abs: f64,
    pub at: f64,
    pub rms: f64,
    /// Largest and RMS pooled seed-to-seed spread.
    pub max_spread: f64,
    pub rms_spread: f64,
    pub within_spread: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct Ensembles {
    pub runs_a: Vec<String>,
    pub runs_b: Vec<String>,
    pub time_unit: String,
    pub curves: Vec<BandDifference>,
    #[serde(skip)]
    pub bands: Vec<Band>,
}

fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

fn fail(run: &RunCurves, message: String) -> CompareError {
    CompareError {
        path: run.dir.display().to_string(),
        message,
    }
}

/// Compares groups `a` and `b` (at least two runs each, times in the same unit) on every curve
/// all their runs have.
pub fn compare_groups(a: &[RunCurves], b: &[RunCurves]) -> Result<Ensembles, CompareError> {
    for group in [a, b] {
        if group.len() < 2 {
            let path = group
                .first()
                .map_or(String::new(), |r| r.dir.display().to_string());
            return Err(CompareError {
                path,
                message: "a seed band needs at least two runs per group".into(),
            });
        }
    }
    let first = &a[0];
    let all: Vec<&RunCurves> = a.iter().chain(b).collect();
    if let Some(other) = all.iter().find(|r| r.time_unit != first.time_unit) {
        return Err(fail(
            other,
            format!(
                "times are in `{}`, those of {} in `{}`",
                other.time_unit,
                first.dir.display(),
                first.time_unit
            ),
        ));
    }
    let mut bands = Vec::new();
    let mut curves = Vec::new();
    for name in first.curves.keys() {
        if all.iter().any(|r| !r.curves.contains_key(name)) {
            continue;
        }
        let lo = all
            .iter()
            .map(|r| r.curves[name][0].0)
            .fold(f64::MIN, f64::max);
        let hi = all
            .iter()
            .map(|r| r.curves[name].last().expect("curves have points").0)
            .fold(f64::MAX, f64::min);
        let times: Vec<f64> = first.curves[name]
            .iter()
            .map(|p| p.0)
            .filter(|t| (lo..=hi).contains(t))
            .collect();
        if times.is_empty() {
            return Err(fail(
                first,
                format!("curve `{name}`: the runs share no time span"),
            ));
        }
        let stats = |group: &[RunCurves]| -> (Vec<f64>, Vec<f64>) {
            times
                .iter()
                .map(|&t| {
                    let ys: Vec<f64> = group
                        .iter()
                        .map(|r| interpolate(&r.curves[name], t))
                        .collect();
                    mean_std(&ys)
                })
                .unzip()
        };
        let (mean_a, std_a) = stats(a);
        let (mean_b, std_b) = stats(b);
        let (mut max_abs, mut at, mut sum_sq) = (0.0f64, times[0], 0.0);
        let (mut max_spread, mut sum_spread) = (0.0f64, 0.0);
        for k in 0..times.len() {
            let d = (mean_b[k] - mean_a[k]).abs();
            if d > max_abs {
                (max_abs, at) = (d, times[k]);
            }
            sum_sq += d * d;
            let spread = ((std_a[k].powi(2) + std_b[k].powi(2)) / 2.0).sqrt();
            max_spread = max_spread.max(spread);
            sum_spread += spread * spread;
        }
        let n = times.len() as f64;
        let (rms, rms_spread) = ((sum_sq / n).sqrt(), (sum_spread / n).sqrt());
        curves.push(BandDifference {
            curve: name.clone(),
            max_abs,
            at,
            rms,
            max_spread,
            rms_spread,
            within_spread: max_abs <= max_spread && rms <= rms_spread,
        });
        bands.push(Band {
            curve: name.clone(),
            times,
            mean: [mean_a, mean_b],
            std: [std_a, std_b],
        });
    }
    let names = |g: &[RunCurves]| g.iter().map(|r| r.dir.display().to_string()).collect();
    Ok(Ensembles {
        runs_a: names(a),
        runs_b: names(b),
        time_unit: first.time_unit.clone(),
        curves,
        bands,
    })
}

impl Ensembles {
    /// The table printed by `wetdem compare ... --against ...`.
    pub fn table(&self) -> String {
        let mut s = format!(
            "A: {}\nB: {}\n\n{:<20} {:>11} {:>11} {:>11} {:>11} {:>11}  {}\n",
            self.runs_a.join(" "),
            self.runs_b.join(" "),
            "curve",
            "max |dY|",
            format!("at [{}]", self.time_unit),
            "RMS dY",
            "max spread",
            "RMS spread",
            "within the spread"
        );
        for c in &self.curves {
            s += &format!(
                "{:<20} {:>11.3e} {:>11.4} {:>11.3e} {:>11.3e} {:>11.3e}  {}\n",
                c.curve,
                c.max_abs,
                c.at,
                c.rms,
                c.max_spread,
                c.rms_spread,
                if c.within_spread { "yes" } else { "no" }
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Characteristics;
    use std::collections::BTreeMap;

    fn run(name: &str, y: impl Fn(f64) -> f64) -> RunCurves {
        let curve = (0..=10)
            .map(|i| (i as f64 * 0.1, y(i as f64 * 0.1)))
            .collect();
        RunCurves {
            dir: name.into(),
            time_unit: "s".into(),
            curves: BTreeMap::from([("Y".to_string(), curve)]),
            characteristics: Characteristics {
                t50: None,
                t90: None,
                final_y: 0.0,
            },
        }
    }

    #[test]
    fn a_shift_inside_the_band_agrees_and_one_outside_does_not() {
        // Group A: 1 - t +- 0.1 t; its sample std is 0.1 t. B is A shifted by `shift` t.
        let group = |shift: f64| -> Vec<RunCurves> {
            [-0.1, 0.0, 0.1]
                .iter()
                .map(|e| run("r", move |t| 1.0 - t + (e + shift) * t))
                .collect()
        };
        let e = compare_groups(&group(0.0), &group(0.05)).unwrap();
        let c = &e.curves[0];
        assert!((c.max_abs - 0.05).abs() < 1e-12 && c.at == 1.0, "{c:?}");
        assert!((c.max_spread - 0.1).abs() < 1e-12, "{c:?}");
        assert!(c.within_spread);
        assert!(!compare_groups(&group(0.0), &group(0.2)).unwrap().curves[0].within_spread);
        assert!(compare_groups(&group(0.0)[..1], &group(0.0)).is_err());
    }
}
