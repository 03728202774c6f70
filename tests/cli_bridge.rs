//! `wetdem bridge` through the real binary.

use std::path::Path;
use std::process::Command;
use wetdem::bridge::{young_laplace, CapillaryModel, Pair, Rupture, RuptureCriterion};

const FIG_4A: [&str; 12] = [
    "--r1", "2.381e-3", "--r2", "2.381e-3", "--volume", "13.6e-12", "--theta1", "0", "--theta2",
    "0", "--sigma", "0.0206",
];

fn wetdem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wetdem"))
        .args(args)
        .output()
        .expect("wetdem runs")
}

/// `wetdem` with these arguments, which must succeed.
fn wetdem_ok(args: &[&str]) -> std::process::Output {
    let out = wetdem(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
}

#[test]
fn curve_of_fig_4a_has_every_model_from_contact_to_rupture() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, png) = (dir.path().join("c.csv"), dir.path().join("c.png"));
    let mut args = vec!["bridge", "curve"];
    args.extend(FIG_4A);
    args.extend([
        "--model",
        "all",
        "--points",
        "50",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    wetdem_ok(&args);
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header,
        [
            "gap_m",
            "rabinovich_N",
            "rabinovich-small-gap_N",
            "willett_N",
            "willett-simple_N",
            "weigert_N",
            "young-laplace-table_N",
            "young-laplace_N"
        ]
    );
    assert_eq!(rows.len(), 50);
    assert_eq!(rows[0][0].parse::<f64>().unwrap(), 0.0);
    assert!(rows.iter().all(|r| r.len() == 8));
    // Contact value of the simplified Willett law: 2 pi sigma R cos(0).
    let contact: f64 = rows[0][4].parse().unwrap();
    assert!((contact / (2.0 * std::f64::consts::PI * 0.0206 * 2.381e-3) - 1.0).abs() < 1e-12);
    // The last row is the largest rupture gap: some model has ended before it.
    assert!(rows.last().unwrap().iter().any(String::is_empty));
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
}

#[test]
fn gaps_are_evaluated_exactly_where_given() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("g.csv");
    let mut args = vec!["bridge", "curve"];
    args.extend(FIG_4A);
    args.extend([
        "--model",
        "rabinovich,young-laplace",
        "--gaps",
        "0,1e-4,5e-4",
        "--out",
        csv.to_str().unwrap(),
    ]);
    wetdem_ok(&args);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["gap_m", "rabinovich_N", "young-laplace_N"]);
    let gaps: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(gaps, [0.0, 1e-4, 5e-4]);
    let pair = Pair::spheres(2.381e-3, 2.381e-3, 0.0, 0.0);
    let rab: f64 = rows[1][1].parse().unwrap();
    assert_eq!(
        rab,
        CapillaryModel::Rabinovich.force(&pair, 13.6e-12, 1e-4, 0.0206)
    );
    let yl: f64 = rows[1][2].parse().unwrap();
    assert!((yl / young_laplace::force(&pair, 13.6e-12, 1e-4, 0.0206).unwrap() - 1.0).abs() < 1e-9);
    // 0.5 mm is past every rupture gap of this bridge.
    assert_eq!(rows[2][1..], ["", ""]);
}

#[test]
fn bad_flags_are_named_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("bad.csv");
    let out_path = csv.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--volume", "-1"], "--volume"),
        (vec!["--r2", "ceiling"], "--r2"),
        (vec!["--theta1", "95"], "--theta1"),
        (vec!["--model", "capillary"], "--model"),
        (vec!["--gaps", "0,x"], "--gaps"),
        (vec!["--points", "1"], "--points"),
        (vec!["--speed", "0.1"], "--viscosity"),
        (vec!["--colour", "red"], "--colour"),
    ];
    for (change, flag) in cases {
        let mut args: Vec<&str> = vec!["bridge", "curve"];
        let mut geometry: Vec<&str> = FIG_4A.to_vec();
        for pair in change.chunks(2) {
            match geometry.iter().position(|a| *a == pair[0]) {
                Some(k) => geometry[k + 1] = pair[1],
                None => geometry.extend(pair),
            }
        }
        args.extend(geometry);
        if !change.contains(&"--model") {
            args.extend(["--model", "all"]);
        }
        if !change.contains(&"--gaps") && !change.contains(&"--points") {
            args.extend(["--points", "5"]);
        }
        args.extend(["--out", out_path]);
        let out = wetdem(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{change:?} succeeded");
        assert!(stderr.contains(flag), "{change:?}: {stderr}");
        assert!(!csv.exists(), "{change:?} wrote a file");
    }
}

/// `wetdem bridge rupture`'s lines, as (name, gap).
fn rupture_lines(args: &[&str]) -> Vec<(String, f64)> {
    let mut all = vec!["bridge", "rupture"];
    all.extend(args);
    let out = wetdem_ok(&all);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let (name, gap) = l.split_once(' ').unwrap();
            (name.to_string(), gap.parse().unwrap())
        })
        .collect()
}

const CRITERIA: [(&str, RuptureCriterion); 3] = [
    ("lian", RuptureCriterion::Lian),
    ("willett", RuptureCriterion::Willett),
    ("willett-unequal", RuptureCriterion::WillettUnequal),
];

#[test]
fn rupture_prints_each_rupture_law_and_young_laplace() {
    // Fig. 4b: unequal spheres, so willett and willett-unequal differ.
    let pair = Pair::spheres(19e-6, 35e-6, 0.0, 0.0);
    let volume = 2e-19;
    // Fig. 4b's pair and volume, as the command takes them.
    let fig4b = [
        "--r1", "19e-6", "--r2", "35e-6", "--volume", "2e-19", "--theta1", "0", "--theta2", "0",
    ];
    let lines = rupture_lines(&fig4b);
    let names: Vec<&str> = lines.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["lian", "willett", "willett-unequal", "young-laplace"]
    );
    for ((_, printed), (_, criterion)) in lines.iter().zip(CRITERIA) {
        let expected = Rupture {
            criterion,
            dynamic: false,
        }
        .gap(&pair, volume, 0.0);
        assert!(
            (printed / expected - 1.0).abs() < 1e-12,
            "{printed} vs {expected}"
        );
    }
    assert!(lines[1].1 != lines[2].1);
    let exact = young_laplace::rupture_gap(&pair, volume).unwrap();
    assert!((lines[3].1 / exact - 1.0).abs() < 1e-12);

    // With a viscosity and a speed the closed-form laws lengthen by 1 + sqrt(Ca), Ca = eta v / sigma;
    // Young-Laplace is the static bridge and does not change.
    let (eta, speed, sigma) = (0.1_f64, 0.01_f64, 0.021_f64);
    let moving = ["--viscosity", "0.1", "--speed", "0.01", "--sigma", "0.021"];
    let dynamic = rupture_lines(&[&fig4b[..], &moving].concat());
    let factor = 1.0 + (eta * speed / sigma).sqrt();
    for ((name, printed), (_, criterion)) in dynamic.iter().zip(CRITERIA) {
        let expected = factor
            * Rupture {
                criterion,
                dynamic: false,
            }
            .gap(&pair, volume, 0.0);
        assert!(
            (printed / expected - 1.0).abs() < 1e-12,
            "{name}: {printed} vs {expected}"
        );
    }
    assert_eq!(dynamic[3], lines[3]);

    let out = wetdem(&[&["bridge", "rupture"][..], &fig4b, &["--viscosity", "0.1"]].concat());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--speed"));
}

#[test]
fn transfer_command() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    wetdem_ok(&[
        "bridge",
        "transfer",
        "--ratio",
        "1",
        "--theta1",
        "40",
        "--theta2",
        "40",
        "--points",
        "10",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["v_star", "t_i"]);
    assert_eq!(rows.len(), 10);
    assert!(rows
        .iter()
        .all(|r| (r[1].parse::<f64>().unwrap() - 0.5).abs() < 1e-12));
}

/// `wetdem validate` writes the whole report; on the Table 4 bridges the tabulated exact law is
/// within 0.5 % RMS of the solver, between spheres and on walls, and every law has its row.
#[test]
fn validate_reports_every_law_s_cost_and_error_on_table_4_bridges() {
    let dir = tempfile::tempdir().unwrap();
    wetdem_ok(&["validate", "--out", dir.path().to_str().unwrap()]);
    assert!(dir.path().join("pareto.png").is_file());
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let section = report
        .split("## Every law's cost against its error")
        .nth(1)
        .expect("the cost-error section");
    for law in CapillaryModel::CLOSED_FORMS {
        assert!(section.contains(&format!("| {} |", law)), "{}", law);
    }
    let row = section
        .lines()
        .find(|l| l.starts_with("| young-laplace-table |"))
        .expect("the table law's row");
    let errors: Vec<f64> = row
        .split('|')
        .filter_map(|c| c.trim().strip_suffix(" %")?.parse().ok())
        .collect();
    assert_eq!(errors.len(), 2, "{row}");
    assert!(errors.iter().all(|&e| e < 0.5), "{row}");
}
