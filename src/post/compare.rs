//! Two post-processed runs side by side: their Y(t) curves on a common time base (the union of
//! both runs' sample times within the span they share, each curve interpolated linearly), the
//! largest and the root-mean-square difference over those times, and the differences of their
//! characteristic numbers.

use super::analysis::{Characteristics, Curve};
use super::report::{RETAINED_CSV, SUMMARY_JSON};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `wetdem post` wrote for one run.
#[derive(Clone, Debug)]
pub struct RunCurves {
    pub dir: PathBuf,
    pub time_unit: String,
    /// "Y" for all particles, then "Y `<class>`" and "Y undersize", as in the CSV header.
    pub curves: BTreeMap<String, Curve>,
    pub characteristics: Characteristics,
}

#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct CompareError {
    pub path: String,
    pub message: String,
}

fn fail(path: &Path, message: impl Into<String>) -> CompareError {
    CompareError {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// Loads a run's `fraction_retained.csv` and `summary.json` from its output directory.
pub fn load(dir: &Path) -> Result<RunCurves, CompareError> {
    let csv_path = dir.join(RETAINED_CSV);
    let mut reader = csv::Reader::from_path(&csv_path).map_err(|e| {
        fail(
            &csv_path,
            format!("cannot read (is this a `wetdem post` output directory?): {e}"),
        )
    })?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| fail(&csv_path, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.first().map(String::as_str) != Some("time") || !header.iter().any(|h| h == "Y") {
        return Err(fail(
            &csv_path,
            "header must start with `time` and have a `Y` column",
        ));
    }
    let mut curves: BTreeMap<String, Curve> = header
        .iter()
        .filter(|h| h.starts_with('Y'))
        .map(|h| (h.clone(), Vec::new()))
        .collect();
    for (row, record) in reader.records().enumerate() {
        let line = row + 2;
        let record = record.map_err(|e| fail(&csv_path, format!("line {line}: {e}")))?;
        let value = |k: usize| -> Result<f64, CompareError> {
            let field = record.get(k).unwrap_or("");
            field.parse().map_err(|_| {
                fail(
                    &csv_path,
                    format!(
                        "line {line}: field `{}`: `{field}` is not a number",
                        header[k]
                    ),
                )
            })
        };
        let t = value(0)?;
        for (k, name) in header
            .iter()
            .enumerate()
            .filter(|(_, h)| h.starts_with('Y'))
        {
            let y = value(k)?;
            curves
                .get_mut(name)
                .expect("curve per Y column")
                .push((t, y));
        }
    }
    if curves["Y"].is_empty() {
        return Err(fail(&csv_path, "no data rows"));
    }
    let json_path = dir.join(SUMMARY_JSON);
    let text = std::fs::read_to_string(&json_path)
        .map_err(|e| fail(&json_path, format!("cannot read: {e}")))?;
    let summary: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| fail(&json_path, format!("line {}: {e}", e.line())))?;
    let characteristics = serde_json::from_value(summary["characteristics"].clone())
        .map_err(|e| fail(&json_path, format!("field `characteristics`: {e}")))?;
    let time_unit = summary["time_unit"]
        .as_str()
        .ok_or_else(|| fail(&json_path, "field `time_unit` missing"))?
        .to_string();
    Ok(RunCurves {
        dir: dir.to_path_buf(),
        time_unit,
        curves,
        characteristics,
    })
}

impl RunCurves {
    /// The run with its times counted from `origin` (its bed's release, say), in its time unit.
    pub fn from_origin(mut self, origin: f64) -> RunCurves {
        for curve in self.curves.values_mut() {
            for point in curve.iter_mut() {
                point.0 -= origin;
            }
        }
        let c = &mut self.characteristics;
        c.t50 = c.t50.map(|t| t - origin);
        c.t90 = c.t90.map(|t| t - origin);
        self
    }
}

/// Linear interpolation of `curve` (ascending times) at `t` within its span.
pub fn interpolate(curve: &Curve, t: f64) -> f64 {
    let i = curve.partition_point(|p| p.0 < t);
    if i == 0 {
        return curve[0].1;
    }
    if i == curve.len() {
        return curve[i - 1].1;
    }
    let ((t0, y0), (t1, y1)) = (curve[i - 1], curve[i]);
    if t1 == t0 {
        y1
    } else {
        y0 + (y1 - y0) * (t - t0) / (t1 - t0)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveDifference {
    pub curve: String,
    /// max |Y_B - Y_A| over the common times.
    pub max_abs: f64,
    /// Time where it occurs.
    pub at: f64,
    pub rms: f64,
    pub points: usize,
}

/// (time, Y of A, Y of B) on the common time base.
pub type Samples = Vec<(f64, f64, f64)>;

/// The difference of two curves on the union of their times within their common span.
pub fn difference(name: &str, a: &Curve, b: &Curve) -> Option<(CurveDifference, Samples)> {
    let lo = a.first()?.0.max(b.first()?.0);
    let hi = a.last()?.0.min(b.last()?.0);
    if lo > hi {
        return None;
    }
    let mut times: Vec<f64> = a
        .iter()
        .chain(b)
        .map(|p| p.0)
        .filter(|t| (lo..=hi).contains(t))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let samples: Samples = times
        .iter()
        .map(|&t| (t, interpolate(a, t), interpolate(b, t)))
        .collect();
    let (mut max_abs, mut at, mut sum_sq) = (0.0f64, lo, 0.0);
    for &(t, ya, yb) in &samples {
        let d = yb - ya;
        if d.abs() > max_abs {
            (max_abs, at) = (d.abs(), t);
        }
        sum_sq += d * d;
    }
    let rms = (sum_sq / samples.len() as f64).sqrt();
    Some((
        CurveDifference {
            curve: name.to_string(),
            max_abs,
            at,
            rms,
            points: samples.len(),
        },
        samples,
    ))
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NumberDifference {
    pub name: String,
    pub a: Option<f64>,
    pub b: Option<f64>,
    /// b - a, when both exist.
    pub difference: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub run_a: String,
    pub run_b: String,
    pub time_unit: String,
    pub curves: Vec<CurveDifference>,
    pub numbers: Vec<NumberDifference>,
    /// Common times with Y of A and of B (all particles).
    #[serde(skip)]
    pub samples: Samples,
}

/// Compares two runs; their time units must agree.
pub fn compare(a: &RunCurves, b: &RunCurves) -> Result<Comparison, CompareError> {
    if a.time_unit != b.time_unit {
        return Err(fail(&b.dir, format!("times are in `{}`, those of {} in `{}`: post-process both with the same --timestep", b.time_unit, a.dir.display(), a.time_unit)));
    }
    let mut curves = Vec::new();
    let mut samples = Vec::new();
    for (name, ca) in &a.curves {
        let Some(cb) = b.curves.get(name) else {
            continue;
        };
        if let Some((d, s)) = difference(name, ca, cb) {
            if name == "Y" {
                samples = s;
            }
            curves.push(d);
        }
    }
    if samples.is_empty() {
        return Err(fail(
            &b.dir,
            format!("its times do not overlap those of {}", a.dir.display()),
        ));
    }
    let number = |name: &str, x: Option<f64>, y: Option<f64>| NumberDifference {
        name: name.into(),
        a: x,
        b: y,
        difference: x.zip(y).map(|(x, y)| y - x),
    };
    let (ka, kb) = (&a.characteristics, &b.characteristics);
    let numbers = vec![
        number("t50", ka.t50, kb.t50),
        number("t90", ka.t90, kb.t90),
        number("final Y", Some(ka.final_y), Some(kb.final_y)),
    ];
    Ok(Comparison {
        run_a: a.dir.display().to_string(),
        run_b: b.dir.display().to_string(),
        time_unit: a.time_unit.clone(),
        curves,
        numbers,
        samples,
    })
}

impl Comparison {
    /// The table printed by `wetdem compare`.
    pub fn table(&self) -> String {
        let mut s = format!(
            "A: {}\nB: {}\n\n{:<24} {:>12} {:>14} {:>12} {:>7}\n",
            self.run_a,
            self.run_b,
            "curve",
            "max |dY|",
            format!("at [{}]", self.time_unit),
            "RMS dY",
            "points"
        );
        for c in &self.curves {
            s += &format!(
                "{:<24} {:>12.4e} {:>14.6e} {:>12.4e} {:>7}\n",
                c.curve, c.max_abs, c.at, c.rms, c.points
            );
        }
        s += &format!(
            "\n{:<10} {:>14} {:>14} {:>14}\n",
            "number", "A", "B", "B - A"
        );
        let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.6e}"));
        for n in &self.numbers {
            s += &format!(
                "{:<10} {:>14} {:>14} {:>14}\n",
                n.name,
                f(n.a),
                f(n.b),
                f(n.difference)
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_of_two_lines_on_the_union_of_their_times() {
        // Y_A = 1 - t/4, Y_B = 1 - t/2 on different grids: dY = -t/4, exact under interpolation.
        let a: Curve = (0..=8)
            .map(|i| (i as f64 * 0.5, 1.0 - i as f64 * 0.125))
            .collect();
        let b: Curve = (0..=3).map(|i| (i as f64, 1.0 - i as f64 * 0.5)).collect();
        let (d, s) = difference("Y", &a, &b).unwrap();
        assert_eq!(s.len(), 7); // 0, 0.5, ..., 3
        assert_eq!(d.max_abs, 0.75);
        assert_eq!(d.at, 3.0);
        let expected_rms = ((0..=6).map(|i| (i as f64 * 0.125).powi(2)).sum::<f64>() / 7.0).sqrt();
        assert!((d.rms - expected_rms).abs() < 1e-15);
    }
}
