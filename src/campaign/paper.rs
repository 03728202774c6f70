//! The paper's statements on its screening results (sections 5.2 and 5.3), each as a check on a
//! campaign's runs. The paper gives its curves as figures only, so the checks are its statements
//! about the experiments (which its DEM, it says, reproduces), put as comparisons of wetdem's
//! seed bands: one case's mean Y(t) above another's by more than twice the standard error of the
//! difference of the means, two cases within a stated distance, a class emptied by a time.
//! Times are from the release of the bed, as in the paper's figures.
//!
//! The statements on the water's effect are read while the bed is being screened: from the
//! release until the dry case of the configuration has made 90 % of its fall in Y over the
//! paper's 20 s. After that every curve tends to the oversize fraction, and a mean over the
//! whole run dilutes a difference the paper's figures show in the first seconds.

use super::results::{band, Band, CaseRuns};
use crate::post::analysis::{passing_time, Curve};
use std::collections::BTreeMap;
use std::fmt::Write;

/// A case's curve over a window of time after the release \[s\].
#[derive(Clone, Copy, Debug)]
pub struct Window {
    pub case: usize,
    pub curve: &'static str,
}

/// What one comparison asks of the runs.
#[derive(Clone, Copy, Debug)]
pub enum Test {
    /// `a` above `b` over `[from, to]`: the window's mean difference exceeds twice the
    /// standard error of the difference of the seed means.
    Above {
        a: Window,
        b: Window,
        from: f64,
        to: f64,
    },
    /// `a` not above `b` over `[from, to]` (the converse of `Above` failing).
    NotAbove {
        a: Window,
        b: Window,
        from: f64,
        to: f64,
    },
    /// `a` within `tolerance` of `b` everywhere in `[from, to]`.
    Within {
        a: Window,
        b: Window,
        from: f64,
        to: f64,
        tolerance: f64,
    },
    /// `a` above `b` at some time of `[from, to]` (a temporary order).
    AboveSomewhere {
        a: Window,
        b: Window,
        from: f64,
        to: f64,
    },
    /// `a`'s mean first at or below `level` at a time of `[from, to]`.
    Emptied {
        a: Window,
        level: f64,
        from: f64,
        to: f64,
    },
    /// `a` above `b` (or, with `above` false, not above it) from the release until case `dry`
    /// has made 90 % of its fall in Y over the paper's run ([`passing_phase`]).
    WhilePassing {
        a: Window,
        b: Window,
        dry: usize,
        above: bool,
    },
}

impl Test {
    fn cases(&self) -> Vec<usize> {
        match *self {
            Test::Above { a, b, .. }
            | Test::NotAbove { a, b, .. }
            | Test::Within { a, b, .. }
            | Test::AboveSomewhere { a, b, .. } => vec![a.case, b.case],
            Test::Emptied { a, .. } => vec![a.case],
            Test::WhilePassing { a, b, dry, .. } => vec![a.case, b.case, dry],
        }
    }
}

/// One statement of the paper and the comparisons that put it to the test.
pub struct Check {
    pub figure: &'static str,
    pub quote: &'static str,
    pub tests: &'static [Test],
}

/// The outcome of one comparison, with the figures it rests on.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    Pass(String),
    Fail(String),
    /// What is missing: cases not run, or runs too short for the window.
    NotRun(String),
}

const fn w(case: usize, curve: &'static str) -> Window {
    Window { case, curve }
}

/// The paper's screening time after the release \[s\].
const PAPER_DURATION: f64 = 20.0;

/// How a statement judged [`Test::WhilePassing`] is read (the module's comment says why).
const WHILE_PASSING: &str =
    "read here: from the release until the dry case has made 90 % of its fall in Y over 20 s";

const fn while_passing(a: usize, b: usize, dry: usize, above: bool) -> Test {
    Test::WhilePassing {
        a: w(a, "Y"),
        b: w(b, "Y"),
        dry,
        above,
    }
}

/// The paper's statements, in its order.
pub const CHECKS: &[Check] = &[
    Check {
        figure: "Fig. 10a",
        quote: "an amplitude of A = 1 mm (now referred to as initial configuration) results in a fast reduction of the fraction retained value until all particles are screened at t ≈ 15 s (read here: the undersize first below 1 % between t = 10 and 20 s)",
        tests: &[Test::Emptied { a: w(1, "Y undersize"), level: 0.01, from: 10.0, to: 20.0 }],
    },
    Check {
        figure: "Fig. 10a",
        quote: "an amplitude of A = 0.8 mm reduces the passing of particles after t = 5 s",
        tests: &[Test::Above { a: w(4, "Y"), b: w(1, "Y"), from: 5.0, to: 20.0 }],
    },
    Check {
        figure: "Fig. 10a",
        quote: "when an aperture size of a = 5.6 mm is applied, the particles pass the apertures fast in the first seconds, but after t = 2 s the passing is reduced and takes longer than in the initial configuration",
        tests: &[Test::Above { a: w(7, "Y undersize"), b: w(1, "Y undersize"), from: 2.0, to: 20.0 }],
    },
    Check {
        figure: "Fig. 10b",
        quote: "the results for dry glass spheres are very similar (read here: within 0.05 in Y at all times)",
        tests: &[
            Test::Within { a: w(10, "Y"), b: w(1, "Y"), from: 0.0, to: 20.0, tolerance: 0.05 },
            Test::Within { a: w(13, "Y"), b: w(4, "Y"), from: 0.0, to: 20.0, tolerance: 0.05 },
        ],
    },
    Check {
        figure: "Fig. 10b",
        quote: "some larger deviations occur when applying a smaller aperture size; the retardation is slightly more intensive",
        tests: &[Test::Above { a: w(16, "Y"), b: w(7, "Y"), from: 2.0, to: 20.0 }],
    },
    Check {
        figure: "Fig. 12a",
        quote: "in the initial configuration, a small liquid amount (M = 5 %) reduces the particle passage",
        tests: &[while_passing(2, 1, 1, true)],
    },
    Check {
        figure: "Fig. 12a",
        quote: "whereas a larger amount (M = 10 %) does not further impair it",
        tests: &[while_passing(3, 2, 1, false)],
    },
    Check {
        figure: "Fig. 12b",
        quote: "when an amplitude of A = 0.8 mm is applied, the fraction retained value is higher if water is added to the particles",
        tests: &[while_passing(5, 4, 4, true), while_passing(6, 4, 4, true)],
    },
    Check {
        figure: "Fig. 12c",
        quote: "until t = 20 s the particle passage is reduced for M = 5 % and even more retarded for M = 10 % (read here: over t = 1-10 s, where the paper's curves part)",
        tests: &[
            Test::Above { a: w(8, "Y"), b: w(7, "Y"), from: 1.0, to: 10.0 },
            Test::Above { a: w(9, "Y"), b: w(8, "Y"), from: 1.0, to: 10.0 },
        ],
    },
    Check {
        figure: "Fig. 12c",
        quote: "the fraction retained is similar after t = 20 s for M = 0 % and M = 5 % (read here: within 0.05) and only slightly larger for M = 10 %",
        tests: &[
            Test::Within { a: w(8, "Y"), b: w(7, "Y"), from: 19.5, to: 20.0, tolerance: 0.05 },
            Test::Above { a: w(9, "Y"), b: w(8, "Y"), from: 19.5, to: 20.0 },
        ],
    },
    Check {
        figure: "Fig. 12d",
        quote: "applying the initial configuration with glass spheres, a larger amount of water increases the fraction retained",
        tests: &[while_passing(11, 10, 10, true), while_passing(12, 11, 10, true)],
    },
    Check {
        figure: "Fig. 12e",
        quote: "the same trends are recognizable for an amplitude of A = 0.8 mm",
        tests: &[while_passing(14, 13, 13, true), while_passing(15, 14, 13, true)],
    },
    Check {
        figure: "Fig. 12f",
        quote: "due to the pegging of the dry particles, fewer particles remain on the screen at t = 20 s if water is added",
        tests: &[
            Test::Above { a: w(16, "Y"), b: w(17, "Y"), from: 19.5, to: 20.0 },
            Test::Above { a: w(16, "Y"), b: w(18, "Y"), from: 19.5, to: 20.0 },
        ],
    },
    Check {
        figure: "Fig. 13",
        quote: "in most of the configurations, the smaller particles pass the apertures faster than the near mesh particles (checked here on the dry cases)",
        tests: &[
            Test::Above { a: w(1, "Y near-mesh"), b: w(1, "Y small"), from: 0.0, to: 20.0 },
            Test::Above { a: w(7, "Y near-mesh"), b: w(7, "Y small"), from: 0.0, to: 20.0 },
            Test::Above { a: w(10, "Y near-mesh"), b: w(10, "Y small"), from: 0.0, to: 20.0 },
            Test::Above { a: w(16, "Y near-mesh"), b: w(16, "Y small"), from: 0.0, to: 20.0 },
        ],
    },
    Check {
        figure: "Fig. 13a",
        quote: "the smaller particles at a liquid amount of M = 10 % need more time to pass the apertures at the beginning (until t = 7 s)",
        tests: &[Test::Above { a: w(3, "Y small"), b: w(1, "Y small"), from: 0.0, to: 7.0 }],
    },
    Check {
        figure: "Fig. 13b",
        quote: "where water is added, the passage is slower in the beginning, but it is not hindered and for M = 5 % even less particles remain on the screen (than dry, at the end)",
        tests: &[Test::Above { a: w(7, "Y undersize"), b: w(8, "Y undersize"), from: 19.5, to: 20.0 }],
    },
    Check {
        figure: "Fig. 13c",
        quote: "the small particles under the influence of a liquid amount of M = 5 % temporarily pass the apertures even slower than the dry near mesh sized particles",
        tests: &[Test::AboveSomewhere { a: w(12, "Y small"), b: w(10, "Y near-mesh"), from: 0.0, to: 20.0 }],
    },
];

/// Mean and standard deviation of a band at `t`, `None` outside the times it covers.
fn at(band: &Band, t: f64) -> Option<(f64, f64)> {
    let (first, last) = (*band.times.first()?, *band.times.last()?);
    if t < first || t > last {
        return None;
    }
    let k = band.times.partition_point(|&s| s < t);
    if band.times[k] == t || k == 0 {
        return Some((band.mean[k], band.std[k]));
    }
    let (t0, t1) = (band.times[k - 1], band.times[k]);
    let f = (t - t0) / (t1 - t0);
    let lerp = |v: &[f64]| v[k - 1] + f * (v[k] - v[k - 1]);
    Some((lerp(&band.mean), lerp(&band.std)))
}

/// Per sample time of `a` in the window: the difference of the means and its standard error.
fn differences(a: &Band, b: &Band, from: f64, to: f64) -> Vec<(f64, f64, f64)> {
    a.times
        .iter()
        .enumerate()
        .filter(|(_, &t)| t >= from && t <= to)
        .filter_map(|(k, &t)| {
            let (mb, sb) = at(b, t)?;
            let se = (a.std[k].powi(2) / a.seeds as f64 + sb.powi(2) / b.seeds as f64).sqrt();
            Some((t, a.mean[k] - mb, se))
        })
        .collect()
}

fn covers(band: &Band, from: f64, to: f64) -> bool {
    band.times.first().is_some_and(|&t| t <= from + 0.05)
        && band.times.last().is_some_and(|&t| t >= to - 0.05)
}

fn seeds_note(a: &Band, b: &Band) -> &'static str {
    if a.seeds < 2 || b.seeds < 2 {
        " (one seed: no band, the standard error is taken as 0)"
    } else {
        ""
    }
}

/// Judges one comparison on the bands of the cases run.
pub fn judge(test: &Test, bands: &dyn Fn(Window) -> Option<Band>) -> Verdict {
    let mut cases = test.cases();
    cases.dedup();
    let missing: Vec<String> = cases
        .into_iter()
        .filter(|&c| bands(w(c, "Y")).is_none())
        .map(|c| c.to_string())
        .collect();
    if !missing.is_empty() {
        return Verdict::NotRun(format!("case {} not run", missing.join(", ")));
    }
    let judged = match *test {
        Test::Above { a, b, from, to } => above(bands, a, b, from, to, true),
        Test::NotAbove { a, b, from, to } => above(bands, a, b, from, to, false),
        Test::Within {
            a,
            b,
            from,
            to,
            tolerance,
        } => within(bands, a, b, from, to, tolerance),
        Test::AboveSomewhere { a, b, from, to } => above_somewhere(bands, a, b, from, to),
        Test::Emptied { a, level, from, to } => emptied(bands, a, level, from, to),
        Test::WhilePassing {
            a,
            b,
            dry,
            above: expected,
        } => passing_phase(bands, dry).and_then(|to| above(bands, a, b, 0.0, to, expected)),
    };
    judged.unwrap_or_else(|not_run| not_run)
}

type Bands<'a> = &'a dyn Fn(Window) -> Option<Band>;

fn verdict(pass: bool, text: String) -> Verdict {
    if pass {
        Verdict::Pass(text)
    } else {
        Verdict::Fail(text)
    }
}

fn name(x: Window) -> String {
    format!("case {} {}", x.case, x.curve)
}

/// The bands of `a` and `b`, both covering the window; else why the test was not run.
fn pair(bands: Bands, a: Window, b: Window, from: f64, to: f64) -> Result<(Band, Band), Verdict> {
    let (Some(ba), Some(bb)) = (bands(a), bands(b)) else {
        return Err(Verdict::NotRun(format!(
            "no curve {} or {}",
            a.curve, b.curve
        )));
    };
    if !covers(&ba, from, to) || !covers(&bb, from, to) {
        return Err(Verdict::NotRun(format!(
            "the runs end before t = {to} s after the release"
        )));
    }
    Ok((ba, bb))
}

/// When case `dry` has made 90 % of its fall in mean Y over the paper's run: the end of the
/// window in which the moisture statements are judged.
pub fn passing_phase(bands: Bands, dry: usize) -> Result<f64, Verdict> {
    let Some(y) = bands(w(dry, "Y")).filter(|b| covers(b, 0.0, PAPER_DURATION)) else {
        return Err(Verdict::NotRun(format!(
            "the runs end before t = {PAPER_DURATION} s after the release: no passing phase of case {dry} yet"
        )));
    };
    let (start, end) = (y.mean[0], y.mean[y.mean.len() - 1]);
    let does_not_pass = || {
        Verdict::NotRun(format!(
            "case {dry} does not pass: mean Y {start:.4} at the release, {end:.4} at the end"
        ))
    };
    if start <= end {
        return Err(does_not_pass());
    }
    let fallen: Curve = y
        .times
        .iter()
        .zip(&y.mean)
        .map(|(&t, &m)| (t, (m - end) / (start - end)))
        .collect();
    passing_time(&fallen, 0.9).ok_or_else(does_not_pass)
}

/// A time in the verdicts' texts: to the hundredth of a second, no trailing zeros.
fn seconds(t: f64) -> f64 {
    (t * 100.0).round() / 100.0
}

/// Whether `a` lies above `b` over the window: the mean difference beyond twice its standard
/// error; passes when that is what `expected` says.
fn above(
    bands: Bands,
    a: Window,
    b: Window,
    from: f64,
    to: f64,
    expected: bool,
) -> Result<Verdict, Verdict> {
    let (ba, bb) = pair(bands, a, b, from, to)?;
    let d = differences(&ba, &bb, from, to);
    let n = d.len().max(1) as f64;
    let mean = d.iter().map(|x| x.1).sum::<f64>() / n;
    let se = (d.iter().map(|x| x.2 * x.2).sum::<f64>() / n).sqrt();
    let is_above = mean > 2.0 * se && mean > 0.0;
    let text = format!(
        "{} - {} over t = {}-{} s: mean {mean:+.4}, 2 SE {:.4}{}",
        name(a),
        name(b),
        seconds(from),
        seconds(to),
        2.0 * se,
        seeds_note(&ba, &bb)
    );
    Ok(verdict(is_above == expected, text))
}

/// Whether `a` and `b` stay within `tolerance` of each other over the window.
fn within(
    bands: Bands,
    a: Window,
    b: Window,
    from: f64,
    to: f64,
    tolerance: f64,
) -> Result<Verdict, Verdict> {
    let (ba, bb) = pair(bands, a, b, from, to)?;
    let (t, worst) = differences(&ba, &bb, from, to)
        .into_iter()
        .map(|x| (x.0, x.1.abs()))
        .fold((from, 0.0), |m, x| if x.1 > m.1 { x } else { m });
    Ok(verdict(
        worst <= tolerance,
        format!(
            "|{} - {}| over t = {from}-{to} s: at most {worst:.4} (at {t:.2} s), tolerance {tolerance}",
            name(a),
            name(b)
        ),
    ))
}

/// Whether `a` lies above `b` beyond twice the standard error at some time of the window.
fn above_somewhere(
    bands: Bands,
    a: Window,
    b: Window,
    from: f64,
    to: f64,
) -> Result<Verdict, Verdict> {
    let (ba, bb) = pair(bands, a, b, from, to)?;
    let (t, d, se) =
        differences(&ba, &bb, from, to)
            .into_iter()
            .fold((from, f64::NEG_INFINITY, 0.0), |m, x| {
                if x.1 - 2.0 * x.2 > m.1 - 2.0 * m.2 {
                    x
                } else {
                    m
                }
            });
    Ok(verdict(
        d > 2.0 * se,
        format!(
            "{} - {}: largest {d:+.4} at {t:.2} s, 2 SE there {:.4}{}",
            name(a),
            name(b),
            2.0 * se,
            seeds_note(&ba, &bb)
        ),
    ))
}

/// Whether the mean of `a` first falls to `level` within the window.
fn emptied(bands: Bands, a: Window, level: f64, from: f64, to: f64) -> Result<Verdict, Verdict> {
    let Some(ba) = bands(a) else {
        return Err(Verdict::NotRun(format!("no curve {}", a.curve)));
    };
    let reached = ba
        .times
        .iter()
        .zip(&ba.mean)
        .find(|(_, &y)| y <= level)
        .map(|(&t, _)| t);
    Ok(match reached {
        Some(t) => verdict(
            (from..=to).contains(&t),
            format!(
                "{} first at {level} or below at t = {t:.2} s ({from}-{to} s asked)",
                name(a)
            ),
        ),
        None if ba.times.last().is_some_and(|&t| t >= to) => Verdict::Fail(format!(
            "{} stays above {level}: {:.4} at the end (t = {:.2} s)",
            name(a),
            ba.mean.last().copied().unwrap_or(f64::NAN),
            ba.times.last().copied().unwrap_or(f64::NAN)
        )),
        None => Verdict::NotRun(format!("the runs end before t = {to} s after the release")),
    })
}

/// Every check judged on a campaign's cases, as a Markdown report.
pub fn report(cases: &BTreeMap<usize, CaseRuns>, engine: &str) -> String {
    let bands = |x: Window| {
        cases
            .get(&x.case)
            .and_then(|c| band(c, x.curve, String::new()))
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# The paper's screening statements, checked on the {engine} campaign\n\n\
         Written by `wetdem campaign`. Each statement of the paper's sections 5.2 and 5.3 about its \
         screening results, and the comparisons of wetdem's seed means that test it (times after \
         the release of the bed; \"2 SE\": twice the standard error of the difference of the two \
         means). Cases run: {}.\n",
        cases
            .iter()
            .map(|(c, r)| format!("{c} ({} seeds)", r.curves.len()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(out, "| figure | the paper says | wetdem | verdict |");
    let _ = writeln!(out, "|---|---|---|---|");
    let mut tally = [0usize; 3];
    for check in CHECKS {
        let verdicts: Vec<Verdict> = check.tests.iter().map(|t| judge(t, &bands)).collect();
        let overall = if verdicts.iter().any(|v| matches!(v, Verdict::NotRun(_))) {
            2
        } else if verdicts.iter().all(|v| matches!(v, Verdict::Pass(_))) {
            0
        } else {
            1
        };
        tally[overall] += 1;
        let details: Vec<String> = verdicts
            .iter()
            .map(|v| match v {
                Verdict::Pass(t) => format!("{t}: yes"),
                Verdict::Fail(t) => format!("{t}: **no**"),
                Verdict::NotRun(t) => t.clone(),
            })
            .collect();
        let reading = if check
            .tests
            .iter()
            .any(|t| matches!(t, Test::WhilePassing { .. }))
        {
            format!(" ({WHILE_PASSING})")
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "| {} | \"{}\"{reading} | {} | {} |",
            check.figure,
            check.quote,
            details.join("; "),
            ["passed", "**failed**", "not run"][overall]
        );
    }
    let _ = writeln!(
        out,
        "\n{} passed, {} failed, {} not run (of {}).",
        tally[0],
        tally[1],
        tally[2],
        CHECKS.len()
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn band(mean: impl Fn(f64) -> f64, std: f64, seeds: usize) -> Band {
        let times: Vec<f64> = (0..=200).map(|k| k as f64 * 0.1).collect();
        Band {
            label: String::new(),
            mean: times.iter().map(|&t| mean(t)).collect(),
            std: vec![std; times.len()],
            times,
            seeds,
        }
    }

    fn lookup<'a>(bands: &'a [(usize, Band)]) -> impl Fn(Window) -> Option<Band> + 'a {
        move |x: Window| {
            bands
                .iter()
                .find(|(c, _)| *c == x.case)
                .map(|(_, b)| b.clone())
        }
    }

    fn outcome(test: &Test, runs: &[(usize, Band)]) -> &'static str {
        match judge(test, &lookup(runs)) {
            Verdict::Pass(_) => "pass",
            Verdict::Fail(_) => "fail",
            Verdict::NotRun(_) => "not run",
        }
    }

    fn above(from: f64, to: f64) -> Test {
        Test::Above {
            a: w(2, "Y"),
            b: w(1, "Y"),
            from,
            to,
        }
    }

    #[test]
    fn a_curve_is_above_another_only_beyond_twice_the_standard_error_of_the_means() {
        let decay = |t: f64| (-t / 4.0).exp();
        // Three seeds each, spread 0.03: the standard error of the difference is 0.0245.
        let clear = [
            (1, band(decay, 0.03, 3)),
            (2, band(|t| decay(t) + 0.06, 0.03, 3)),
        ];
        assert_eq!(outcome(&above(0.0, 20.0), &clear), "pass");
        let within_noise = [
            (1, band(decay, 0.03, 3)),
            (2, band(|t| decay(t) + 0.04, 0.03, 3)),
        ];
        assert_eq!(outcome(&above(0.0, 20.0), &within_noise), "fail");
        // The same offset with ten times the seeds is resolved.
        let many = [
            (1, band(decay, 0.03, 30)),
            (2, band(|t| decay(t) + 0.04, 0.03, 30)),
        ];
        assert_eq!(outcome(&above(0.0, 20.0), &many), "pass");
        let not_above = Test::NotAbove {
            a: w(2, "Y"),
            b: w(1, "Y"),
            from: 0.0,
            to: 20.0,
        };
        assert_eq!(outcome(&not_above, &within_noise), "pass");
        assert_eq!(outcome(&not_above, &clear), "fail");
    }

    #[test]
    fn a_missing_case_or_a_short_run_is_not_judged() {
        let one = [(1, band(|t| 1.0 - t / 40.0, 0.01, 3))];
        assert_eq!(
            judge(&above(0.0, 20.0), &lookup(&one)),
            Verdict::NotRun("case 2 not run".into())
        );
        let short = |mut b: Band| {
            b.times.truncate(51);
            b.mean.truncate(51);
            b.std.truncate(51);
            b
        };
        let both = [
            (1, short(band(|_| 0.5, 0.01, 3))),
            (2, short(band(|_| 0.9, 0.01, 3))),
        ];
        assert_eq!(outcome(&above(0.0, 20.0), &both), "not run");
        assert_eq!(outcome(&above(0.0, 5.0), &both), "pass");
    }

    #[test]
    fn the_water_is_judged_while_the_dry_case_passes_not_over_its_converged_tail() {
        // Dry: Y falls from 1 to the oversize fraction 1/3 with a time constant of 1.5 s, so it
        // has made 90 % of its fall at 1.5 ln 10 = 3.45 s. Wet: 0.05 above it for 3 s only.
        let dry = |t: f64| 1.0 / 3.0 + 2.0 / 3.0 * (-t / 1.5).exp();
        let runs = [
            (1, band(dry, 0.01, 3)),
            (
                2,
                band(|t| dry(t) + if t < 3.0 { 0.05 } else { 0.0 }, 0.01, 3),
            ),
        ];
        let end = passing_phase(&lookup(&runs), 1).unwrap();
        assert!((end - 1.5 * 10f64.ln()).abs() < 0.01, "{end}");
        assert_eq!(outcome(&above(0.0, 20.0), &runs), "fail");
        assert_eq!(outcome(&while_passing(2, 1, 1, true), &runs), "pass");
        assert_eq!(outcome(&while_passing(2, 1, 1, false), &runs), "fail");
        // A dry case that has not run the paper's 20 s has no passing phase to read.
        let mut short = runs[0].1.clone();
        for v in [&mut short.times, &mut short.mean, &mut short.std] {
            v.truncate(101);
        }
        let cut = [(1, short), runs[1].clone()];
        assert_eq!(outcome(&while_passing(2, 1, 1, true), &cut), "not run");
    }

    #[test]
    fn a_class_is_emptied_when_its_mean_first_reaches_the_level() {
        let emptied = |from, to| Test::Emptied {
            a: w(1, "Y"),
            level: 0.01,
            from,
            to,
        };
        // exp(-t) reaches 0.01 at t = ln 100 = 4.6 s.
        let runs = [(1, band(|t| (-t).exp(), 0.0, 3))];
        assert_eq!(outcome(&emptied(4.0, 5.0), &runs), "pass");
        assert_eq!(outcome(&emptied(4.0, 4.5), &runs), "fail");
        assert_eq!(outcome(&emptied(10.0, 20.0), &runs), "fail");
        let stays = [(1, band(|_| 0.2, 0.0, 3))];
        assert_eq!(outcome(&emptied(10.0, 20.0), &stays), "fail");
    }

    #[test]
    fn every_check_names_cases_of_table_4() {
        for check in CHECKS {
            for test in check.tests {
                assert!(test.cases().iter().all(|c| (1..=18).contains(c)));
            }
        }
    }
}
