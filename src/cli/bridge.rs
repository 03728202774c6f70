//! `wetdem bridge`: single-bridge force-gap curves, rupture gaps and transfer ratios.

use super::CliResult;
use std::path::PathBuf;
use wetdem::bridge::curve::{CurveModel, PullOff};
use wetdem::bridge::rupture::capillary_number;
use wetdem::bridge::transfer::{transfer_ratio, TransferPartner, TransferShape, TABLE_V_STAR_MAX};
use wetdem::bridge::{young_laplace, Pair, Rupture, RuptureCriterion, UnknownName, Viscous};
use wetdem::output::write_csv;
use wetdem::plot::{line_chart, Chart, Series};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// The force-gap curve from contact to rupture, for each model, as CSV (and PNG).
    Curve(CurveArgs),
    /// Each rupture law's gap, and Young-Laplace's: one `name gap_m` per line.
    Rupture(RuptureArgs),
    /// The transfer ratio T_i against V* in [0, 0.5] (the paper's Fig. 7), as CSV (and PNG).
    Transfer(TransferArgs),
}

/// The bridge: two spheres, or a sphere and a wall.
#[derive(clap::Args, Clone)]
struct Geometry {
    /// Radius of sphere 1, m.
    #[arg(long, value_name = "M", value_parser = positive)]
    r1: f64,
    /// Radius of sphere 2, m, or `wall`.
    #[arg(long, value_name = "M|wall", value_parser = radius_or_wall)]
    r2: SecondBody,
    /// Bridge volume, m^3.
    #[arg(long, value_name = "M3", value_parser = positive)]
    volume: f64,
    /// Contact angle on sphere 1, degrees.
    #[arg(long, value_name = "DEG", value_parser = contact_angle)]
    theta1: f64,
    /// Contact angle on sphere 2 or the wall, degrees.
    #[arg(long, value_name = "DEG", value_parser = contact_angle)]
    theta2: f64,
}

#[derive(Clone, Copy, Debug)]
enum SecondBody {
    Sphere(f64),
    Wall,
}

impl Geometry {
    fn pair(&self) -> Pair {
        let (t1, t2) = (self.theta1.to_radians(), self.theta2.to_radians());
        match self.r2 {
            SecondBody::Sphere(r) => Pair::spheres(self.r1, r, t1, t2),
            SecondBody::Wall => Pair::wall(self.r1, t1, t2),
        }
    }
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new("sampling").required(true).args(["points", "gaps"])))]
struct CurveArgs {
    #[command(flatten)]
    geometry: Geometry,
    /// Surface tension, N/m.
    #[arg(long, value_name = "N/M", value_parser = positive)]
    sigma: f64,
    /// Liquid viscosity, Pa s (with --speed: adds the viscous force of the separation).
    #[arg(long, value_name = "PAS", value_parser = non_negative, requires = "speed")]
    viscosity: Option<f64>,
    /// Separation speed, m/s (with --viscosity).
    #[arg(long, value_name = "M/S", value_parser = non_negative, requires = "viscosity")]
    speed: Option<f64>,
    /// Models, comma-separated, or `all`.
    #[arg(long, value_name = "NAME[,NAME...]|all", value_parser = models)]
    model: ModelList,
    /// Number of gaps, equally spaced from contact to the largest rupture gap of the models.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    points: Option<u32>,
    /// Gaps to evaluate at, m, comma-separated.
    #[arg(long, value_name = "G1,G2,...", value_parser = gap_list)]
    gaps: Option<GapList>,
    /// Rupture law that ends the closed-form curves: auto, lian, willett, willett-unequal.
    #[arg(long, value_name = "LAW", default_value = "auto", value_parser = rupture_criterion)]
    rupture: RuptureCriterion,
    /// Output CSV: `gap_m` and one `<model>_N` column per model.
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// Also draw the curves into this PNG.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct RuptureArgs {
    #[command(flatten)]
    geometry: Geometry,
    /// Liquid viscosity, Pa s (with --speed and --sigma: the closed-form laws get Pitois'
    /// dynamic factor 1 + sqrt(Ca)).
    #[arg(long, value_name = "PAS", value_parser = non_negative, requires_all = ["speed", "sigma"])]
    viscosity: Option<f64>,
    /// Separation speed, m/s (with --viscosity).
    #[arg(long, value_name = "M/S", value_parser = non_negative, requires = "viscosity")]
    speed: Option<f64>,
    /// Surface tension, N/m (for the capillary number, with --viscosity).
    #[arg(long, value_name = "N/M", value_parser = positive, requires = "viscosity")]
    sigma: Option<f64>,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new("partner").required(true).args(["theta2", "wall_theta"])))]
struct TransferArgs {
    /// r_j / r_i (or r_wire / r_i with --wire); ignored for a wall.
    #[arg(long, value_name = "R", value_parser = positive, default_value = "1")]
    ratio: f64,
    /// Contact angle on particle i, degrees.
    #[arg(long, value_name = "DEG", value_parser = contact_angle)]
    theta1: f64,
    /// Contact angle on partner j (a sphere, or a wire with --wire), degrees.
    #[arg(long, value_name = "DEG", value_parser = contact_angle)]
    theta2: Option<f64>,
    /// The partner is a large wall with this contact angle, degrees.
    #[arg(long, value_name = "DEG", value_parser = contact_angle, conflicts_with = "wire")]
    wall_theta: Option<f64>,
    /// The partner is a wire of radius ratio * r_i.
    #[arg(long)]
    wire: bool,
    /// Number of V* values, equally spaced in (0, 0.5].
    #[arg(long, value_name = "N", default_value = "101", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    points: u32,
    /// Output CSV: `v_star` and `t_i` (empty where the parabola has no solution).
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// Also draw T_i against V* into this PNG.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

#[derive(Clone, Debug)]
struct ModelList(Vec<CurveModel>);

#[derive(Clone, Debug)]
struct GapList(Vec<f64>);

fn number(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("`{s}` is not finite"))
    }
}

fn positive(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("must be positive, got {s}"))
    }
}

fn non_negative(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("must not be negative, got {s}"))
    }
}

fn contact_angle(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if (0.0..90.0).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "contact angle must lie in [0, 90) degrees, got {s}"
        ))
    }
}

fn radius_or_wall(s: &str) -> Result<SecondBody, String> {
    if s == "wall" {
        Ok(SecondBody::Wall)
    } else {
        positive(s)
            .map(SecondBody::Sphere)
            .map_err(|e| format!("{e} (a radius in m, or `wall`)"))
    }
}

fn models(s: &str) -> Result<ModelList, String> {
    if s == "all" {
        return Ok(ModelList(CurveModel::all()));
    }
    let mut list = Vec::new();
    for name in s.split(',') {
        let m: CurveModel = name.trim().parse()?;
        if list.contains(&m) {
            return Err(format!("model `{m}` is listed twice"));
        }
        list.push(m);
    }
    Ok(ModelList(list))
}

fn gap_list(s: &str) -> Result<GapList, String> {
    let gaps = s
        .split(',')
        .map(|g| non_negative(g).map_err(|e| format!("gap {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(GapList(gaps))
}

fn rupture_criterion(s: &str) -> Result<RuptureCriterion, String> {
    match s.parse().map_err(|e: UnknownName| e.to_string())? {
        RuptureCriterion::YoungLaplace => Err(
            "young-laplace is not a closed-form law: the exact rupture gap ends the young-laplace curves, and `wetdem bridge rupture` prints it".into(),
        ),
        closed => Ok(closed),
    }
}

pub fn run(args: Args) -> CliResult {
    match args.command {
        Command::Curve(a) => curve(a),
        Command::Rupture(a) => rupture(a),
        Command::Transfer(a) => transfer(a),
    }
}

fn curve(args: CurveArgs) -> CliResult {
    let pull = PullOff {
        pair: args.geometry.pair(),
        volume: args.geometry.volume,
        sigma: args.sigma,
        viscous: match (args.viscosity, args.speed) {
            (Some(eta), Some(speed)) => Some((
                Viscous {
                    eta,
                    ..Viscous::default()
                },
                speed,
            )),
            _ => None,
        },
        rupture: Rupture {
            criterion: args.rupture,
            dynamic: false,
        },
    };
    let curves = args
        .model
        .0
        .iter()
        .map(|&m| pull.curve(m).map_err(|e| format!("--model {m}: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let gaps: Vec<f64> = match (&args.gaps, args.points) {
        (Some(GapList(g)), _) => g.clone(),
        (None, Some(n)) => {
            let end = curves.iter().map(|c| c.rupture_gap).fold(0.0, f64::max);
            (0..n).map(|k| end * k as f64 / (n - 1) as f64).collect()
        }
        (None, None) => unreachable!("clap requires --points or --gaps"),
    };
    let mut columns = Vec::with_capacity(curves.len());
    for c in &curves {
        let column = gaps
            .iter()
            .map(|&g| {
                pull.force(c, g)
                    .map_err(|e| format!("--model {}: at gap {g:e} m: {e}", c.model))
            })
            .collect::<Result<Vec<_>, _>>()?;
        columns.push(column);
    }
    let mut header = vec!["gap_m".to_string()];
    header.extend(curves.iter().map(|c| format!("{}_N", c.model)));
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let rows = gaps.iter().enumerate().map(|(k, g)| {
        let mut row = vec![format!("{g:e}")];
        row.extend(
            columns
                .iter()
                .map(|col| col[k].map(|f| format!("{f:e}")).unwrap_or_default()),
        );
        row
    });
    write_csv(&args.out, &header_refs, rows)?;
    if let Some(png) = &args.plot {
        let series: Vec<Series> = curves
            .iter()
            .zip(&columns)
            .map(|(c, col)| {
                let points = gaps
                    .iter()
                    .zip(col)
                    .filter_map(|(&g, f)| f.map(|f| (g, f)))
                    .collect();
                match c.model {
                    CurveModel::YoungLaplace => Series::markers(c.model.name(), points),
                    CurveModel::Law(_) => Series::line(c.model.name(), points),
                }
            })
            .collect();
        let chart = Chart {
            title: "Liquid bridge force".into(),
            x_label: "gap S [m]".into(),
            y_label: "force [N]".into(),
        };
        line_chart(png, &chart, &series)?;
    }
    Ok(())
}

/// The closed-form rupture laws `wetdem bridge rupture` prints, by their CLI names.
const RUPTURE_LAWS: [(&str, RuptureCriterion); 3] = [
    ("lian", RuptureCriterion::Lian),
    ("willett", RuptureCriterion::Willett),
    ("willett-unequal", RuptureCriterion::WillettUnequal),
];

fn rupture(args: RuptureArgs) -> CliResult {
    let pair = args.geometry.pair();
    let volume = args.geometry.volume;
    let capillary_number = match (args.viscosity, args.speed, args.sigma) {
        (Some(eta), Some(speed), Some(sigma)) => Some(capillary_number(eta, speed, sigma)),
        _ => None,
    };
    // Young-Laplace first: if the geometry is outside its range nothing is printed.
    let exact =
        young_laplace::rupture_gap(&pair, volume).map_err(|e| format!("young-laplace: {e}"))?;
    for (name, criterion) in RUPTURE_LAWS {
        let law = Rupture {
            criterion,
            dynamic: capillary_number.is_some(),
        };
        println!(
            "{name} {:e}",
            law.gap(&pair, volume, capillary_number.unwrap_or(0.0))
        );
    }
    println!("young-laplace {exact:e}");
    Ok(())
}

fn transfer(args: TransferArgs) -> CliResult {
    let theta_i = args.theta1.to_radians();
    let shape = match (args.wall_theta, args.theta2) {
        (Some(w), _) => TransferShape::large_wall(theta_i, w.to_radians()),
        (None, Some(t2)) => TransferShape {
            partner: if args.wire {
                TransferPartner::Wire
            } else {
                TransferPartner::Sphere
            },
            ratio: args.ratio,
            theta_i,
            theta_j: t2.to_radians(),
        },
        (None, None) => unreachable!("clap requires --theta2 or --wall-theta"),
    };
    let n = args.points as usize;
    let v_stars: Vec<f64> = (1..=n)
        .map(|k| TABLE_V_STAR_MAX * k as f64 / n as f64)
        .collect();
    let values: Vec<Option<f64>> = v_stars
        .iter()
        .map(|&v| transfer_ratio(&shape, v).ok())
        .collect();
    let rows = v_stars.iter().zip(&values).map(|(v, t)| {
        [
            format!("{v:e}"),
            t.map(|t| format!("{t:.12}")).unwrap_or_default(),
        ]
    });
    write_csv(&args.out, &["v_star", "t_i"], rows)?;
    if let Some(png) = &args.plot {
        let points = v_stars
            .iter()
            .zip(&values)
            .filter_map(|(&v, t)| t.map(|t| (v, t)))
            .collect();
        let chart = Chart {
            title: "Transfer ratio".into(),
            x_label: "V*".into(),
            y_label: "T_i".into(),
        };
        line_chart(png, &chart, &[Series::line("T_i", points)])?;
    }
    Ok(())
}
