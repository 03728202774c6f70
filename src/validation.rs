//! The validation report: the paper's section-3 single-bridge cases, every closed-form law
//! against the exact Young-Laplace bridge, the rupture laws against Young-Laplace's rupture
//! gaps (including which radius ordering of the unequal-sphere law they confirm), the
//! transfer-ratio trends of the paper's Fig. 7, and run time against error.

use crate::bridge::capillary::CapillaryLaw;
use crate::bridge::curve::{CurveModel, ModelCurve, PullOff};
use crate::bridge::tables::{Family, YoungLaplace};
use crate::bridge::transfer::{
    exact_split, transfer_ratio, TransferPartner, TransferShape, TransferTable,
};
use crate::bridge::young_laplace::{Branch, YoungLaplaceError};
use crate::bridge::{
    CapillaryModel, CapillaryVisitor, Named, Pair, Partner, Rabinovich, Rupture, RuptureCriterion,
    Viscous, WeigertRipperger,
};
use crate::output::write_atomic;
use crate::plot::{line_chart, Chart, PlotError, Series};
use std::fmt::Write as _;
use std::hint::black_box;
use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    #[error("case {case}: {source}")]
    YoungLaplace {
        case: String,
        source: YoungLaplaceError,
    },
    #[error("transfer ratio: {0}")]
    Transfer(#[from] crate::bridge::transfer::TransferError),
    #[error("young-laplace table: {0}")]
    Table(#[from] crate::bridge::tables::TableError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error("{}: {source}", path.display())]
    Output {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
}

/// Gaps per curve, equally spaced from contact to the larger rupture gap.
const CURVE_POINTS: usize = 200;

/// One pull-off case of the paper's section 3.
pub struct Case {
    pub id: &'static str,
    pub title: String,
    pub pull: PullOff,
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn static_pull(pair: Pair, volume: f64, sigma: f64) -> PullOff {
    PullOff {
        pair,
        volume,
        sigma,
        viscous: None,
        rupture: Rupture::default(),
    }
}

/// The paper's section-3 cases. The paper gives no surface tension for Fig. 4b; relative errors
/// do not depend on it (every force is proportional to sigma), and 27 mN/m (the oils of
/// Rabinovich et al., 24-28 mN/m) is used.
pub fn cases() -> Vec<Case> {
    let mut cases = vec![
        Case {
            id: "fig4a",
            title: "Fig. 4a: equal spheres r = 2.381 mm, V = 13.6e-12 m3, theta = 0, sigma = 20.6 mN/m".into(),
            pull: static_pull(Pair::spheres(2.381e-3, 2.381e-3, 0.0, 0.0), 13.6e-12, 0.0206),
        },
        Case {
            id: "fig4b",
            title: "Fig. 4b: spheres r = 19 and 35 um, V = 2e-19 m3, theta = 0, sigma = 27 mN/m".into(),
            pull: static_pull(Pair::spheres(19e-6, 35e-6, 0.0, 0.0), 2e-19, 0.027),
        },
        Case {
            id: "fig5a-1",
            title: "Fig. 5a conf. 1: sphere-wall r = 12 um, V = 7e-19 m3, theta = 0, sigma = 26 mN/m".into(),
            pull: static_pull(Pair::wall(12e-6, 0.0, 0.0), 7e-19, 0.026),
        },
        Case {
            id: "fig5a-2",
            title: "Fig. 5a conf. 2: sphere-wall r = 25 um, V = 170e-19 m3, theta = 10 deg, sigma = 26 mN/m".into(),
            pull: static_pull(Pair::wall(25e-6, deg(10.0), deg(10.0)), 170e-19, 0.026),
        },
    ];
    for (id, speed) in [
        ("fig5b-0.1mm/s", 1e-4),
        ("fig5b-1mm/s", 1e-3),
        ("fig5b-10mm/s", 1e-2),
    ] {
        cases.push(Case {
            id,
            title: format!(
                "Fig. 5b: equal spheres r = 4 mm, V = 5e-10 m3, theta = 10 deg, sigma = 21 mN/m, eta = 0.1 Pa s, separating at {} mm/s (Pitois + Goldman added)",
                speed * 1e3
            ),
            pull: PullOff {
                viscous: Some((Viscous { eta: 0.1, ..Viscous::default() }, speed)),
                ..static_pull(Pair::spheres(4e-3, 4e-3, deg(10.0), deg(10.0)), 5e-10, 0.021)
            },
        });
    }
    cases
}

/// One law's error against Young-Laplace on one case.
#[derive(Clone, Debug)]
pub struct LawError {
    pub model: CurveModel,
    /// Max and RMS relative force error over the gaps where both bridges exist.
    pub max_rel: f64,
    pub rms_rel: f64,
    /// The same over the first half of the exact bridge's life (S < S_rup/2), where most
    /// bridges of a moving granular bed live and which decides a law's use in DEM.
    pub early_max_rel: f64,
    pub early_rms_rel: f64,
}

fn max_and_rms(rel: &[f64]) -> (f64, f64) {
    let max = rel.iter().copied().fold(0.0, f64::max);
    let rms = (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt();
    (max, rms)
}

pub struct CaseResult {
    pub id: &'static str,
    pub title: String,
    pub yl_rupture: f64,
    pub law_rupture: f64,
    pub laws: Vec<LawError>,
    /// Largest relative difference between the neck and contact-line forces of Young-Laplace.
    pub yl_consistency: f64,
    /// Largest relative change of Young-Laplace's forces and rupture gap when its steps are
    /// halved.
    pub yl_discretisation: f64,
    pub plot: String,
}

fn yl_error(case: &str) -> impl Fn(YoungLaplaceError) -> ValidationError + '_ {
    move |source| ValidationError::YoungLaplace {
        case: case.to_string(),
        source,
    }
}

/// An exact curve, the gaps it is sampled at, and its forces there (`None` past its rupture).
type ExactCurve = (ModelCurve, Vec<f64>, Vec<Option<f64>>);

/// The exact curve of `pull` at [`CURVE_POINTS`] gaps from contact to the larger of its rupture
/// gap and the closed-form laws'.
fn exact_curve(pull: &PullOff) -> Result<ExactCurve, YoungLaplaceError> {
    let yl = pull.curve(CurveModel::YoungLaplace)?;
    let end = yl.rupture_gap.max(pull.law_rupture_gap());
    let gaps: Vec<f64> = (0..CURVE_POINTS)
        .map(|k| end * k as f64 / (CURVE_POINTS - 1) as f64)
        .collect();
    let exact = gaps
        .iter()
        .map(|&g| pull.force(&yl, g))
        .collect::<Result<_, _>>()?;
    Ok((yl, gaps, exact))
}

/// `model`'s error against the exact forces `exact` at `gaps` (where both bridges exist), and
/// its forces there.
fn law_error(
    pull: &PullOff,
    model: CurveModel,
    gaps: &[f64],
    exact: &[Option<f64>],
    exact_rupture: f64,
) -> Result<(LawError, Vec<Option<f64>>), YoungLaplaceError> {
    let curve = pull.curve(model)?;
    let forces: Vec<Option<f64>> = gaps
        .iter()
        .map(|&g| pull.force(&curve, g))
        .collect::<Result<_, _>>()?;
    let rel: Vec<(f64, f64)> = gaps
        .iter()
        .zip(forces.iter().zip(exact))
        .filter_map(|(&g, (f, e))| Some((g, (f.as_ref()? / e.as_ref()? - 1.0).abs())))
        .collect();
    let all: Vec<f64> = rel.iter().map(|&(_, r)| r).collect();
    let early: Vec<f64> = rel
        .iter()
        .filter(|&&(g, _)| g < 0.5 * exact_rupture)
        .map(|&(_, r)| r)
        .collect();
    let (max_rel, rms_rel) = max_and_rms(&all);
    let (early_max_rel, early_rms_rel) = max_and_rms(&early);
    let law = LawError {
        model,
        max_rel,
        rms_rel,
        early_max_rel,
        early_rms_rel,
    };
    Ok((law, forces))
}

fn run_case(case: &Case, dir: &Path) -> Result<CaseResult, ValidationError> {
    let pull = &case.pull;
    let err = yl_error(case.id);
    let (yl, gaps, exact) = exact_curve(pull).map_err(&err)?;
    let branch = Branch::solve(&pull.pair, pull.volume).map_err(&err)?;
    let law_rupture = pull.law_rupture_gap();
    let mut yl_consistency: f64 = 0.0;
    for &g in gaps.iter().filter(|&&g| g <= yl.rupture_gap) {
        let m = branch.meniscus_at(g, pull.sigma).map_err(&err)?;
        for f in [m.force_contact_1, m.force_contact_2] {
            yl_consistency = yl_consistency.max(((f - m.force_neck) / m.force_neck).abs());
        }
    }
    let refined = Branch::solve_refined(&pull.pair, pull.volume, 2.0).map_err(&err)?;
    let mut yl_discretisation = (refined.rupture_gap() / branch.rupture_gap() - 1.0).abs();
    for &g in gaps.iter().filter(|&&g| g <= yl.rupture_gap).step_by(10) {
        let (a, b) = (
            branch.force(g, pull.sigma).map_err(&err)?,
            refined.force(g, pull.sigma).map_err(&err)?,
        );
        yl_discretisation = yl_discretisation.max((a / b - 1.0).abs());
    }
    let mut laws = Vec::new();
    let mut series = Vec::new();
    let scale = if pull.viscous.is_some() {
        1.0 / (pull.sigma * pull.pair.r_h())
    } else {
        1.0
    };
    let x_scale = if pull.viscous.is_some() {
        1.0 / pull.pair.r_h()
    } else {
        1.0
    };
    let laws_only = CurveModel::all()
        .into_iter()
        .filter(|m| matches!(m, CurveModel::Law(_)));
    for model in laws_only {
        let (law, forces) = law_error(pull, model, &gaps, &exact, yl.rupture_gap).map_err(&err)?;
        laws.push(law);
        let points = gaps
            .iter()
            .zip(&forces)
            .filter_map(|(&g, f)| f.map(|f| (g * x_scale, f * scale)))
            .collect();
        series.push(Series::line(model.name(), points));
    }
    let points = gaps
        .iter()
        .zip(&exact)
        .filter_map(|(&g, f)| f.map(|f| (g * x_scale, f * scale)))
        .step_by(4)
        .collect();
    series.push(Series::markers("young-laplace", points));
    let plot = format!("{}.png", case.id.replace('/', "-per-").replace('.', "_"));
    let (x_label, y_label) = if pull.viscous.is_some() {
        ("S / R_h", "F_tot / (sigma R_h)")
    } else {
        ("gap S [m]", "F_cap [N]")
    };
    let chart = Chart {
        title: case.id.to_string(),
        x_label: x_label.into(),
        y_label: y_label.into(),
    };
    line_chart(&dir.join(&plot), &chart, &series)?;
    Ok(CaseResult {
        id: case.id,
        title: case.title.clone(),
        yl_rupture: yl.rupture_gap,
        law_rupture,
        laws,
        yl_consistency,
        yl_discretisation,
        plot,
    })
}

/// Where `weigert` and `rabinovich-small-gap` lose their accuracy, shown on the equal-sphere
/// static cases (for equal spheres the exact filling angle and the laws' angle refer to the
/// same radius).
fn far_off_section(w: &mut String, cases: &[Case]) -> Result<(), ValidationError> {
    let _ = writeln!(
        w,
        "### Where weigert and rabinovich-small-gap lose their accuracy
"
    );
    let _ = writeln!(
        w,
        "Both laws are implemented as published (validation/models.md section 2; `weigert` term by term as in YADE's \
         `Law2_ScGeom_ViscElCapPhys_Basic::Weigert_f`: R = R_h, d = 2 R_h, S the full gap, S/2 in r1); their errors \
         are the laws' own. Both are accurate near contact and depart as the bridge stretches, as the paper's Fig. 4 \
         discussion says of Weigert and Ripperger (\"best result for a very small distance but large discrepancies \
         for larger distances\").\n\n\
         **weigert.** The toroid is not what fails: fed with the exact (Young-Laplace) half-filling angle it stays \
         within 7 % of Young-Laplace up to S_rup/4 and within 15 % up to S_rup/2 (column 6 below). What fails is the volume \
         correlation V = 0.12 (2R)^3 (1 + 6 S/(2R)) (1 + 1.1 sin th) sin^4 beta, made for the large filling angles of \
         packed beds: its gap term grows like sin^4 beta where the exact bridge's grows like beta^2 \
         (V ~ pi R^2 beta^2 S + pi R^3 beta^4/2 for small beta), so at the filling angles of these cases the \
         correlation's beta hardly changes with the gap while the exact one falls, and the force stays near its \
         contact value.\n\n\
         **rabinovich-small-gap.** The paper's eq. 15 keeps the immersion depth at its contact value \
         d0 = sqrt(V/(2 pi R_h)) (two spheres; sqrt(V/(pi r)) on a wall) in the meniscus term. The exact depth falls \
         like V/(2 pi R_h S) once S exceeds d0, so the exact meniscus term decays like 1/S^2 and this one like 1/S; \
         their ratio (1 + S/(2d))/(1 + S/(2 d0)) is several times one at the rupture gap, where S/d0 is about 8 \
         (V* = 1e-3) to 16 (V* = 1e-5). The form holds for S well below d0 only.\n"
    );
    let _ = writeln!(
        w,
        "| case | S / S_rup | beta exact [deg] | beta weigert [deg] | weigert / YL | toroid with exact beta / YL | rabinovich-small-gap / YL | S / d0 |\n|---|---|---|---|---|---|---|---|"
    );
    let mut seen = Vec::new();
    for c in cases {
        let pull = &c.pull;
        let equal =
            matches!(pull.pair.partner, Partner::Sphere { radius } if radius == pull.pair.r_i);
        if !equal || seen.contains(&(pull.pair.r_i, pull.volume)) {
            continue;
        }
        seen.push((pull.pair.r_i, pull.volume));
        let err = yl_error(c.id);
        let branch = Branch::solve(&pull.pair, pull.volume).map_err(&err)?;
        let d0 = Rabinovich::immersion_depth(&pull.pair, pull.volume, 0.0);
        for fraction in [0.0, 0.1, 0.25, 0.5, 0.75, 1.0] {
            let gap = fraction * branch.rupture_gap();
            let m = branch.meniscus_at(gap, pull.sigma).map_err(&err)?;
            let exact = m.force();
            let ratio = |model: CapillaryModel| {
                model.force(&pull.pair, pull.volume, gap, pull.sigma) / exact
            };
            let _ = writeln!(
                w,
                "| {} | {fraction:.2} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.2} |",
                c.id.trim_end_matches("-0.1mm/s"),
                m.beta_1.to_degrees(),
                WeigertRipperger::filling_angle(&pull.pair, pull.volume, gap).to_degrees(),
                ratio(CapillaryModel::Weigert),
                WeigertRipperger::toroid_force(&pull.pair, m.beta_1, gap, pull.sigma) / exact,
                ratio(CapillaryModel::RabinovichSmallGap),
                gap / d0
            );
        }
    }
    let _ = writeln!(
        w,
        "\nFor choosing a law, the columns S < S_rup/2 of the tables above are the relevant ones. There `willett` \
         is the closest (RMS 1-3 %), then `rabinovich` and `willett-simple` (RMS 4-14 %); `weigert` (equal spheres above) is within 10 % \
         of Young-Laplace only in the first tenth of the bridge's life, and `rabinovich-small-gap` only while \
         S < d0 on top of the exact-depth law's own error.\n"
    );
    Ok(())
}

/// Eq. 32 (Willett unequal spheres) with the radii in either order: `larger_first` puts the
/// larger radius in r_a (what `RuptureCriterion::WillettUnequal` implements); the other order
/// is the hypothesis the Young-Laplace rupture gaps are to rule out, so it lives only here.
fn eq32(pair: &Pair, volume: f64, larger_first: bool) -> f64 {
    let r_j = match pair.partner {
        Partner::Sphere { radius } => radius,
        Partner::Wall => f64::INFINITY,
    };
    let (big, small) = (pair.r_i.max(r_j), pair.r_i.min(r_j));
    let (r_a, r_b) = if larger_first {
        (big, small)
    } else {
        (small, big)
    };
    let r_h = pair.sphere_equivalent_radius();
    let v_star = volume / r_h.powi(3);
    let q = if r_a.is_finite() { r_b / r_a } else { 0.0 };
    r_h * (1.0 + (pair.theta_i + pair.theta_j) / 8.0 * (1.0 + q))
        * (v_star.cbrt() + (q / 2.0 - 0.4) * v_star.powf(2.0 / 3.0))
}

pub struct OrderingRow {
    pub ratio: f64,
    pub theta_deg: f64,
    pub v_star: f64,
    pub yl: f64,
    pub larger_first: f64,
    pub smaller_first: f64,
}

fn ordering_rows() -> Result<Vec<OrderingRow>, ValidationError> {
    let mut rows = Vec::new();
    for ratio in [35.0 / 19.0, 2.0, 4.0, 10.0] {
        for theta_deg in [0.0, 20.0] {
            for v_star in [1e-3, 1e-2, 0.05] {
                let pair = Pair::spheres(1e-3, ratio * 1e-3, deg(theta_deg), deg(theta_deg));
                let volume = v_star * pair.r_h().powi(3);
                let yl = Branch::solve(&pair, volume)
                    .map_err(yl_error("eq. 32 ordering"))?
                    .rupture_gap();
                rows.push(OrderingRow {
                    ratio,
                    theta_deg,
                    v_star,
                    yl,
                    larger_first: eq32(&pair, volume, true),
                    smaller_first: eq32(&pair, volume, false),
                });
            }
        }
    }
    Ok(rows)
}

struct Timing {
    what: String,
    seconds: f64,
    error: String,
}

fn time_per_call<F: FnMut(usize) -> f64>(calls: usize, mut f: F) -> f64 {
    let start = Instant::now();
    let mut acc = 0.0;
    for k in 0..calls {
        acc += f(k);
    }
    black_box(acc);
    start.elapsed().as_secs_f64() / calls as f64
}

/// Writes `dir`/report.md and its PNGs; returns the report's path.
pub fn write_report(dir: &Path) -> Result<std::path::PathBuf, ValidationError> {
    let output = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ValidationError::Output { path, source }
    };
    std::fs::create_dir_all(dir).map_err(output(dir))?;
    let cases = cases();
    let results = cases
        .iter()
        .map(|c| run_case(c, dir))
        .collect::<Result<Vec<_>, _>>()?;
    let mut md = String::new();
    let w = &mut md;
    let _ = writeln!(w, "# wetdem validation report\n");
    let _ = writeln!(
        w,
        "Generated by `wetdem validate`. Every closed-form law of `src/core/bridge` is compared with wetdem's exact \
         Young-Laplace solver (`src/core/bridge/young_laplace.rs`: axisymmetric meniscus of constant mean curvature, contact \
         angle on each body, fixed volume, no gravity). Forces are attractive positive.\n"
    );

    accuracy_section(w, &results);
    curves_section(w, &results);
    far_off_section(w, &cases)?;
    rupture_section(w, &cases, &results);
    ordering_section(w)?;
    transfer_section(w, dir)?;
    timing_section(w, &results)?;
    pareto_section(w, dir)?;

    let path = dir.join("report.md");
    write_atomic(&path, |f| f.write_all(md.as_bytes())).map_err(output(&path))?;
    Ok(path)
}

/// The solver's own consistency: the force's first integral and the step halving.
fn accuracy_section(w: &mut String, results: &[CaseResult]) {
    let _ = writeln!(w, "## Young-Laplace accuracy\n");
    let worst = results.iter().map(|r| r.yl_consistency).fold(0.0, f64::max);
    let steps = results
        .iter()
        .map(|r| r.yl_discretisation)
        .fold(0.0, f64::max);
    let _ = writeln!(
        w,
        "The axial force is a first integral of the meniscus, so its values at the neck and at both contact lines must \
         agree. Largest relative difference over all {} gaps of all cases below: **{worst:.1e}**. \
         Halving the integration steps changes forces and rupture gaps by at most **{steps:.1e}** (relative). \
         The unit tests also hold F = dE/dS (surface energy, central difference) to 1e-5, the small-volume limits \
         2 pi sigma R_h cos(theta) and 4 pi sigma r cos(theta), sphere swap symmetry and the plane as the limit of a \
         sphere of radius 1e6 r.\n",
        CURVE_POINTS
    );
}

/// Each case's force-gap curve with every law's errors against Young-Laplace.
fn curves_section(w: &mut String, results: &[CaseResult]) {
    let _ = writeln!(w, "## Force-gap curves: each law against Young-Laplace\n");
    let _ = writeln!(
        w,
        "Errors are relative to Young-Laplace over {CURVE_POINTS} equally spaced gaps from contact, taken where both the \
         law's bridge (which ends at the default rupture law's gap) and the exact one exist; the rupture-gap error is \
         that of the default rupture law (`willett` for equal radii, `willett-unequal` otherwise; walls as a sphere of \
         infinite radius) against Young-Laplace's. For Fig. 5b the same viscous force (Pitois normal, Goldman) is added \
         to each law and to Young-Laplace, so the errors there are of the total force.\n"
    );
    for r in results {
        let _ = writeln!(
            w,
            "### {}\n\n{}\n\n![{}]({})\n",
            r.id, r.title, r.id, r.plot
        );
        let _ = writeln!(
            w,
            "Young-Laplace rupture gap {:.4e} m; default rupture law {:.4e} m (error {:+.2} %).\n",
            r.yl_rupture,
            r.law_rupture,
            100.0 * (r.law_rupture / r.yl_rupture - 1.0)
        );
        let _ = writeln!(
            w,
            "| law | max rel. error | RMS rel. error | max, S < S_rup/2 | RMS, S < S_rup/2 |\n|---|---|---|---|---|"
        );
        for l in &r.laws {
            let _ = writeln!(
                w,
                "| {} | {:.2} % | {:.2} % | {:.2} % | {:.2} % |",
                l.model,
                100.0 * l.max_rel,
                100.0 * l.rms_rel,
                100.0 * l.early_max_rel,
                100.0 * l.early_rms_rel
            );
        }
        let _ = writeln!(w);
    }
}

/// Every rupture criterion's gap against Young-Laplace's fold, per pull case.
fn rupture_section(w: &mut String, cases: &[Case], results: &[CaseResult]) {
    let _ = writeln!(w, "## Rupture laws against Young-Laplace\n");
    let _ = writeln!(
        w,
        "| case | Young-Laplace [m] | lian | willett | willett-unequal |\n|---|---|---|---|---|"
    );
    for (c, r) in cases
        .iter()
        .zip(results)
        .filter(|(c, _)| c.pull.viscous.is_none() || c.id == "fig5b-0.1mm/s")
    {
        let mut row = format!(
            "| {} | {:.4e} |",
            c.id.trim_end_matches("-0.1mm/s"),
            r.yl_rupture
        );
        for criterion in [
            RuptureCriterion::Lian,
            RuptureCriterion::Willett,
            RuptureCriterion::WillettUnequal,
        ] {
            let g = Rupture {
                criterion,
                dynamic: false,
            }
            .gap(&c.pull.pair, c.pull.volume, 0.0);
            let _ = write!(row, " {:+.2} % |", 100.0 * (g / r.yl_rupture - 1.0));
        }
        let _ = writeln!(w, "{row}");
    }
    let _ = writeln!(w);
}

/// Which ordering of the radii eq. 32 (willett-unequal) means, settled by Young-Laplace.
fn ordering_section(w: &mut String) -> Result<(), ValidationError> {
    let rows = ordering_rows()?;
    let mean = |f: &dyn Fn(&OrderingRow) -> f64| {
        rows.iter().map(|r| (f(r) / r.yl - 1.0).abs()).sum::<f64>() / rows.len() as f64
    };
    let (err_large, err_small) = (mean(&|r| r.larger_first), mean(&|r| r.smaller_first));
    let wins = rows
        .iter()
        .filter(|r| (r.larger_first / r.yl - 1.0).abs() < (r.smaller_first / r.yl - 1.0).abs())
        .count();
    let verdict = if err_large < err_small {
        "r_a = the larger radius, r_b = the smaller"
    } else {
        "r_a = the smaller radius, r_b = the larger"
    };
    let _ = writeln!(w, "### Which ordering of eq. 32 (willett-unequal)\n");
    let _ = writeln!(
        w,
        "Eq. 32, S_rup = R_h (1 + (th_i + th_j)/8 (1 + r_b/r_a)) (V*^(1/3) + (r_b/(2 r_a) - 2/5) V*^(2/3)), evaluated with \
         both orderings of the radii, against Young-Laplace rupture gaps of unequal spheres (equal angles on both):\n"
    );
    let _ = writeln!(w, "| r_large/r_small | theta [deg] | V* | Young-Laplace / R_h | r_a larger | r_a smaller |\n|---|---|---|---|---|---|");
    for r in &rows {
        let r_h = 2.0 * r.ratio / (1.0 + r.ratio) * 1e-3;
        let _ = writeln!(
            w,
            "| {:.3} | {} | {} | {:.4} | {:+.2} % | {:+.2} % |",
            r.ratio,
            r.theta_deg,
            r.v_star,
            r.yl / r_h,
            100.0 * (r.larger_first / r.yl - 1.0),
            100.0 * (r.smaller_first / r.yl - 1.0)
        );
    }
    let _ = writeln!(
        w,
        "\nMean absolute error: r_a larger {:.2} %, r_a smaller {:.2} %; the larger-first ordering is closer in {wins} of {} cases. \
         **The Young-Laplace rupture gaps confirm {verdict}.** (`willett-unequal` implements r_a = larger.)\n",
        100.0 * err_large,
        100.0 * err_small,
        rows.len()
    );
    Ok(())
}

fn transfer_section(w: &mut String, dir: &Path) -> Result<(), ValidationError> {
    let _ = writeln!(w, "## Transfer ratio (the paper's Fig. 7)\n");
    let _ = writeln!(
        w,
        "T_i from the six-equation parabola at the default rupture law's gap (validation/models.md section 6), against V*. \
         Empty stretches at small V* are volumes for which no parabola that stays off the axis holds the bridge at \
         that gap (small contact angles); the run-time table holds the value at the smallest solvable V* there.\n"
    );
    for (panel, th) in [("a", 10.0), ("b", 40.0)] {
        let shapes = [1.0, 1.5, 2.0, 4.0].map(|q| (format!("r_i/r_j = {q}"), sphere_shape(q, th)));
        let title = format!("Fig. 7{panel}: spheres, theta_i = theta_j = {th} deg");
        transfer_panel(w, dir, panel, title, &shapes)?;
    }
    for (panel, th_i) in [("c", 10.0), ("d", 40.0)] {
        let shapes = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]
            .map(|t| (format!("theta_w = {t}"), wall_shape(th_i, t)));
        let title = format!("Fig. 7{panel}: large wall, theta_i = {th_i} deg");
        transfer_panel(w, dir, panel, title, &shapes)?;
    }
    transfer_table(w);
    transfer_against_exact(w);
    wall_split_rows(w);
    Ok(())
}

/// The parabola's T_i, to four digits, or `-` where no parabola holds the bridge.
fn transfer_cell(shape: TransferShape, v: f64) -> String {
    transfer_ratio(&shape, v)
        .map(|t| format!("{t:.4}"))
        .unwrap_or_else(|_| "-".into())
}

/// One panel of Fig. 7: T_i against V* for each named shape, plotted and linked.
fn transfer_panel(
    w: &mut String,
    dir: &Path,
    panel: &str,
    title: String,
    shapes: &[(String, TransferShape)],
) -> Result<(), ValidationError> {
    let v_stars: Vec<f64> = (1..=100).map(|k| 0.005 * k as f64).collect();
    let series: Vec<Series> = shapes
        .iter()
        .map(|(name, shape)| {
            let curve = (v_stars.iter())
                .filter_map(|&v| transfer_ratio(shape, v).ok().map(|t| (v, t)))
                .collect();
            Series::line(name.clone(), curve)
        })
        .collect();
    let plot = format!("fig7{panel}.png");
    line_chart(
        &dir.join(&plot),
        &Chart {
            title,
            x_label: "V*".into(),
            y_label: "T_i".into(),
        },
        &series,
    )?;
    let _ = writeln!(w, "![Fig. 7{panel}]({plot})\n");
    Ok(())
}

/// T_i at a few volumes for the shapes of Fig. 7, and the trends the unit tests check.
fn transfer_table(w: &mut String) {
    let _ = writeln!(
        w,
        "| shape | V* = 0.05 | 0.1 | 0.2 | 0.3 | 0.4 | 0.5 |\n|---|---|---|---|---|---|---|"
    );
    let shapes = [
        ("spheres r_i/r_j = 1, 10/10 deg", sphere_shape(1.0, 10.0)),
        ("spheres r_i/r_j = 2, 10/10 deg", sphere_shape(2.0, 10.0)),
        ("spheres r_i/r_j = 4, 10/10 deg", sphere_shape(4.0, 10.0)),
        ("spheres r_i/r_j = 2, 40/40 deg", sphere_shape(2.0, 40.0)),
        ("spheres r_i/r_j = 4, 40/40 deg", sphere_shape(4.0, 40.0)),
        ("wall, theta_i 10, theta_w 0", wall_shape(10.0, 0.0)),
        ("wall, theta_i 10, theta_w 50", wall_shape(10.0, 50.0)),
        ("wall, theta_i 40, theta_w 0", wall_shape(40.0, 0.0)),
        ("wall, theta_i 40, theta_w 50", wall_shape(40.0, 50.0)),
    ];
    for (name, shape) in shapes {
        let cells = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5].map(|v| transfer_cell(shape, v));
        let _ = writeln!(w, "| {name} | {} |", cells.join(" | "));
    }
    let _ = writeln!(
        w,
        "\nTrends (checked by the unit tests of `src/core/bridge/transfer.rs`): equal partners give 0.5; T_i grows with \
         r_i/r_j and, for unequal spheres at 10 and 40 deg, with V*; a smaller contact angle on i, or a larger one on \
         the wall, gives i more liquid. Not reproduced: the paper's statement that for walls T_i rises with V* when \
         theta_i < theta_w and falls when theta_i > theta_w; with validation/models.md's construction (the wall side of an \
         equal-sphere shape, no cap subtracted) the table shows the opposite, because the uncapped wall side gains \
         volume faster than the sphere side as the bridge grows.\n"
    );
}

/// The parabola's split of sphere pairs against the exact meniscus's at its fold.
fn transfer_against_exact(w: &mut String) {
    let _ = writeln!(w, "### Against the exact meniscus\n");
    let _ = writeln!(
        w,
        "Young-Laplace gives the liquid on each side of the neck plane at its own rupture gap, an independent estimate \
         of T_i (the split of a real bridge also depends on the dynamics of the pinch-off):\n"
    );
    let _ = writeln!(w, "| r_i/r_j | theta [deg] | V* | parabola | Young-Laplace at its fold |\n|---|---|---|---|---|");
    for (q, th, v) in [
        (2.0, 10.0, 0.05),
        (2.0, 10.0, 0.2),
        (2.0, 40.0, 0.05),
        (4.0, 40.0, 0.2),
        (1.0, 10.0, 0.1),
    ] {
        let shape = sphere_shape(q, th);
        let exact = exact_split(&shape, v)
            .map(|t| format!("{t:.4}"))
            .unwrap_or_else(|e| format!("({e})"));
        let _ = writeln!(
            w,
            "| {q} | {th} | {v} | {} | {exact} |",
            transfer_cell(shape, v)
        );
    }
}

/// Spheres of radius ratio r_i/r_j = `q`, both at `th` degrees.
fn sphere_shape(q: f64, th: f64) -> TransferShape {
    TransferShape {
        partner: TransferPartner::Sphere,
        ratio: 1.0 / q,
        theta_i: deg(th),
        theta_j: deg(th),
    }
}

/// A sphere on a large wall, angles in degrees.
fn wall_shape(th_i: f64, th_w: f64) -> TransferShape {
    TransferShape::large_wall(deg(th_i), deg(th_w))
}

/// The exact split of sphere-wall bridges at their folds beside the parabola's, over V*, and
/// the trend each shows: the test of the paper's statement that T_i rises with V* when
/// theta_i < theta_w and falls when theta_i > theta_w.
fn wall_split_rows(w: &mut String) {
    let v_stars = [0.02, 0.05, 0.1, 0.2];
    let _ = writeln!(
        w,
        "\nSphere on a wall (V* = V / r_i^3; each cell: parabola / Young-Laplace at its fold; glass on steel is \
         15/45 deg, POM on steel 40/45):\n"
    );
    let _ = writeln!(
        w,
        "| theta_i / theta_w [deg] | {} | trend with V*, parabola / Young-Laplace |\n|---|---|---|---|---|---|",
        v_stars.map(|v| format!("V* = {v}")).join(" | ")
    );
    let trend = |values: &[Option<f64>]| {
        let known: Vec<f64> = values.iter().flatten().copied().collect();
        match known.windows(2).map(|p| p[1] - p[0]).collect::<Vec<_>>() {
            d if d.is_empty() => "unknown",
            d if d.iter().all(|&x| x > 0.0) => "rises",
            d if d.iter().all(|&x| x < 0.0) => "falls",
            _ => "not monotone",
        }
    };
    // (theta_i < theta_w, the exact trend) per shape, for the verdict on the paper's statement.
    let mut verdicts = Vec::new();
    for (th_i, th_w) in [
        (10.0, 50.0),
        (15.0, 45.0),
        (40.0, 45.0),
        (40.0, 0.0),
        (10.0, 0.0),
    ] {
        let shape = wall_shape(th_i, th_w);
        let exact: Vec<Option<f64>> = v_stars
            .iter()
            .map(|&v| exact_split(&shape, v).ok())
            .collect();
        let approximate: Vec<Option<f64>> = v_stars
            .iter()
            .map(|&v| transfer_ratio(&shape, v).ok())
            .collect();
        let cells: Vec<String> = approximate
            .iter()
            .zip(&exact)
            .map(|(a, e)| {
                let show = |x: &Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.4}"));
                format!("{} / {}", show(a), show(e))
            })
            .collect();
        let _ = writeln!(
            w,
            "| {th_i} / {th_w} | {} | {} / {} |",
            cells.join(" | "),
            trend(&approximate),
            trend(&exact)
        );
        verdicts.push((th_i < th_w, trend(&exact)));
    }
    let agree = verdicts
        .iter()
        .filter(|(wetter, t)| *t == if *wetter { "rises" } else { "falls" })
        .count();
    let _ = writeln!(
        w,
        "\nThe paper's statement (T_i rises with V* when theta_i < theta_w, falls when theta_i > theta_w) holds for \
         the exact split in {agree} of these {} shapes. (Past V* = 0.18 the glass-on-steel fold is short: \
         validation/models.md section 2.)\n",
        verdicts.len()
    );
}

/// One law's time per force call over the first part of a bridge: (pair, volume, its
/// rupture gap). Called as the engines call it, with the bridge's constants kept.
struct TimeLaw<'a>(&'a Pair, f64, f64);

impl CapillaryVisitor for TimeLaw<'_> {
    type Out = f64;
    fn visit<C: CapillaryLaw>(self, law: C) -> f64 {
        let TimeLaw(pair, volume, s_rup) = self;
        let constants = pair.constants();
        let terms = law.volume_terms(pair, volume);
        time_per_call(200_000, |i| {
            law.force_with(
                pair,
                &constants,
                &terms,
                volume,
                black_box(s_rup * (i % 1000) as f64 * 1e-3),
                0.027,
            )
        })
    }
}

impl TimeLaw<'_> {
    fn of(self, law: CapillaryModel, tables: &YoungLaplace) -> f64 {
        match law {
            CapillaryModel::YoungLaplace => self.visit(tables.clone()),
            closed => closed.dispatch(self),
        }
    }
}

fn timing_section(w: &mut String, results: &[CaseResult]) -> Result<(), ValidationError> {
    let _ = writeln!(w, "## Run time against error\n");
    let _ = writeln!(
        w,
        "Timed inside `wetdem validate` (wall clock per call, one thread, this machine, the build `wetdem` was run \
         from; each law called as the engines call it, with the bridge's constants kept; `cargo bench --bench \
         bridge_laws` measures the same with criterion). Error: RMS relative force error against Young-Laplace, \
         mean over the static cases above.\n"
    );
    let pair = Pair::spheres(19e-6, 35e-6, 0.0, 0.0);
    let volume = 2e-19;
    let s_rup = Rupture::default().gap(&pair, volume, 0.0);
    let statics: Vec<&CaseResult> = results
        .iter()
        .filter(|r| !r.id.starts_with("fig5b"))
        .collect();
    let table = YoungLaplace::build_every(&[Family::of(&pair).0])?;
    let mut rows = Vec::new();
    // In the order of each case's laws (CurveModel::all).
    for (k, law) in CapillaryModel::all().enumerate() {
        let seconds = TimeLaw(&pair, volume, s_rup).of(law, &table);
        let model = CurveModel::Law(law);
        let mean_rms =
            statics.iter().map(|r| r.laws[k].rms_rel).sum::<f64>() / statics.len() as f64;
        rows.push(Timing {
            what: format!("{model} force"),
            seconds,
            error: format!("{:.2} %", 100.0 * mean_rms),
        });
    }
    let branch = Branch::solve(&pair, volume).map_err(yl_error("timing"))?;
    let gap_end = branch.rupture_gap();
    let seconds = time_per_call(200, |i| {
        branch
            .force(gap_end * (i as f64 + 0.5) / 200.0, 0.027)
            .unwrap_or(f64::NAN)
    });
    rows.push(Timing {
        what: "young-laplace force (branch solved)".into(),
        seconds,
        error: "reference".into(),
    });
    let seconds = time_per_call(5, |_| {
        Branch::solve(&pair, black_box(volume))
            .map(|b| b.rupture_gap())
            .unwrap_or(f64::NAN)
    });
    rows.push(Timing {
        what: "young-laplace branch and rupture gap".into(),
        seconds,
        error: "reference".into(),
    });
    let shape = TransferShape {
        partner: TransferPartner::Sphere,
        ratio: 0.5,
        theta_i: deg(40.0),
        theta_j: deg(40.0),
    };
    let probes: Vec<f64> = (0..500).map(|k| 0.5 * (k as f64 + 0.5) / 500.0).collect();
    let exact: Vec<f64> = probes
        .iter()
        .map(|&v| transfer_ratio(&shape, v))
        .collect::<Result<_, _>>()?;
    let seconds = time_per_call(50, |i| {
        transfer_ratio(&shape, probes[i * 7 % 500]).unwrap_or(f64::NAN)
    });
    rows.push(Timing {
        what: "transfer ratio, direct solve".into(),
        seconds,
        error: "reference".into(),
    });
    for points in [11, 51, 201] {
        let table = TransferTable::build(shape, points)?;
        let max_err = probes
            .iter()
            .zip(&exact)
            .map(|(&v, &t)| (table.lookup(v) - t).abs())
            .fold(0.0, f64::max);
        let seconds = time_per_call(1_000_000, |i| table.lookup(black_box(probes[i % 500])));
        rows.push(Timing {
            what: format!("transfer table lookup, {points} nodes"),
            seconds,
            error: format!("max abs. {max_err:.1e}"),
        });
    }
    let _ = writeln!(w, "| what | time per call | error |\n|---|---|---|");
    for t in rows {
        let _ = writeln!(
            w,
            "| {} | {} | {} |",
            t.what,
            human_time(t.seconds),
            t.error
        );
    }
    let _ = writeln!(
        w,
        "\n(transfer: r_j/r_i = 0.5, 40/40 deg; forces: Fig. 4b geometry)\n"
    );
    Ok(())
}

/// Every capillary law's cost against its error over a bridge's life on the bridges of Table 4,
/// between spheres and on walls: the front a scene's law is chosen from.
fn pareto_section(w: &mut String, dir: &Path) -> Result<(), ValidationError> {
    let (pom, steel) = (deg(40.0), deg(45.0));
    let v_stars = [1e-3, 1e-2, 0.05];
    let kinds = [
        (
            "spheres",
            [
                Pair::spheres(2.5e-3, 2.5e-3, pom, pom),
                Pair::spheres(2.5e-3, 3.5e-3, pom, pom),
            ],
        ),
        (
            "walls",
            [Pair::wall(2.5e-3, pom, steel), Pair::wall(5e-3, pom, steel)],
        ),
    ];
    let families: Vec<Family> = kinds
        .iter()
        .flat_map(|(_, pairs)| pairs.iter().map(|p| Family::of(p).0))
        .collect();
    let tables = YoungLaplace::build_every(&families)?;
    let laws: Vec<CapillaryModel> = CapillaryModel::all().collect();
    // (ns per call, RMS error) per law, per kind.
    let mut front = vec![Vec::new(); laws.len()];
    for (_, pairs) in &kinds {
        let pulls: Vec<PullOff> = pairs
            .iter()
            .flat_map(|p| v_stars.map(|v| static_pull(*p, v * p.r_i.powi(3), 0.0728)))
            .collect();
        let exact = pulls
            .iter()
            .map(exact_curve)
            .collect::<Result<Vec<_>, _>>()
            .map_err(yl_error("pareto"))?;
        let timed = &pulls[1];
        for (k, &law) in laws.iter().enumerate() {
            let mut rms = 0.0;
            for (pull, (yl, gaps, forces)) in pulls.iter().zip(&exact) {
                let (e, _) = law_error(pull, CurveModel::Law(law), gaps, forces, yl.rupture_gap)
                    .map_err(yl_error("pareto"))?;
                rms += e.rms_rel / pulls.len() as f64;
            }
            let s_rup = exact[1].0.rupture_gap;
            let seconds = TimeLaw(&timed.pair, timed.volume, s_rup).of(law, &tables);
            front[k].push((seconds, rms));
        }
    }
    let _ = writeln!(
        w,
        "## Every law's cost against its error, on the bridges of Table 4\n"
    );
    let _ = writeln!(
        w,
        "RMS relative force error against Young-Laplace over a bridge's life ({CURVE_POINTS} gaps from contact to \
         rupture), mean over V* = 1e-3, 1e-2 and 0.05 and two pairs: POM spheres (40 deg) of 2.5 mm with 2.5 and \
         3.5 mm, and POM spheres of 2.5 and 5 mm on steel (45 deg). Time per call as in the section above (the \
         table law's tables built beforehand). Plot: `pareto.png`, both axes logarithmic.\n"
    );
    let _ = writeln!(
        w,
        "| law | spheres: time | spheres: RMS error | walls: time | walls: RMS error |\n|---|---|---|---|---|"
    );
    let mut series = Vec::new();
    for (law, points) in laws.iter().zip(&front) {
        let model = CurveModel::Law(*law);
        let _ = writeln!(
            w,
            "| {model} | {} | {:.2} % | {} | {:.2} % |",
            human_time(points[0].0),
            100.0 * points[0].1,
            human_time(points[1].0),
            100.0 * points[1].1
        );
        for ((kind, _), &(seconds, rms)) in kinds.iter().zip(points) {
            let at = ((seconds * 1e9).log10(), (100.0 * rms).log10());
            series.push(Series::markers(format!("{model}, {kind}"), vec![at]));
        }
    }
    let _ = writeln!(w, "\n![pareto](pareto.png)\n");
    let chart = Chart {
        title: "capillary laws: cost against error (Table 4 bridges)".into(),
        x_label: "log10 time per call [ns]".into(),
        y_label: "log10 RMS force error [%]".into(),
    };
    line_chart(&dir.join("pareto.png"), &chart, &series)?;
    Ok(())
}

fn human_time(s: f64) -> String {
    if s < 1e-6 {
        format!("{:.1} ns", s * 1e9)
    } else if s < 1e-3 {
        format!("{:.2} us", s * 1e6)
    } else {
        format!("{:.2} ms", s * 1e3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_has_every_case_its_plots_and_the_ordering_verdict() {
        let dir = tempfile::tempdir().unwrap();
        let path = write_report(dir.path()).unwrap();
        let text = std::fs::read_to_string(path).unwrap();
        for case in cases() {
            assert!(text.contains(&format!("### {}", case.id)), "{}", case.id);
        }
        for png in [
            "fig4a.png",
            "fig4b.png",
            "fig5a-1.png",
            "fig5a-2.png",
            "fig5b-1mm-per-s.png",
            "fig7a.png",
            "fig7d.png",
        ] {
            assert_eq!(
                &std::fs::read(dir.path().join(png)).unwrap()[1..4],
                b"PNG",
                "{png}"
            );
        }
        assert!(text.contains("confirm r_a = the larger radius"));
    }

    #[test]
    fn both_orderings_of_eq_32_agree_for_equal_radii_and_the_larger_first_one_is_the_implemented_law(
    ) {
        let equal = Pair::spheres(1e-3, 1e-3, 0.2, 0.2);
        assert!((eq32(&equal, 1e-11, true) / eq32(&equal, 1e-11, false) - 1.0).abs() < 1e-15);
        let law = Rupture {
            criterion: RuptureCriterion::WillettUnequal,
            dynamic: false,
        };
        for pair in [
            Pair::spheres(1e-3, 3e-3, 0.1, 0.3),
            Pair::spheres(3e-3, 1e-3, 0.3, 0.1),
            Pair::wall(1e-3, 0.2, 0.4),
        ] {
            let v = 1e-11;
            assert!(
                (eq32(&pair, v, true) / law.gap(&pair, v, 0.0) - 1.0).abs() < 1e-12,
                "{pair:?}"
            );
        }
    }
}
