//! `wetdem post` and `wetdem compare` end to end on real LIGGGHTS dumps.

mod post_common;

use post_common::{counts, dump_files, runs, TIMESTEP};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn wetdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wetdem"))
        .args(args)
        .output()
        .unwrap()
}

/// `wetdem post` of a run's text dumps into `out`.
fn post_command(run: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_wetdem"));
    command
        .arg("post")
        .arg(run.join("text"))
        .arg("--out")
        .arg(out)
        .args(["--bin-flag", "v_inbin", "--timestep", &TIMESTEP.to_string()])
        .args(["--aperture", "0.0045"])
        .args(extra);
    command
}

fn post(run: &Path, out: &Path, extra: &[&str]) -> Output {
    post_command(run, out, extra).output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(path: PathBuf) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn post_writes_curves_plots_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let run = &runs().serial;
    let out = dir.path().join("serial");
    let meshes: Vec<String> = dump_files(&run.join("mesh"), "vtk")
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let mut extra = vec![
        "--liquid",
        "f_liq",
        "--liquid-density",
        "1000",
        "--wall-liquid",
        "area",
    ];
    extra.extend(meshes.iter().map(String::as_str));
    ok(&post(run, &out, &extra));
    for f in [
        "fraction_retained.csv",
        "counts.csv",
        "liquid.csv",
        "fraction_retained.png",
        "liquid.png",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        6,
        "no partial files left"
    );
    let summary = json(out.join("summary.json"));
    let liggghts = counts(run);
    let final_y = summary["characteristics"]["final_y"].as_f64().unwrap();
    let last_row = std::fs::read_to_string(out.join("fraction_retained.csv"))
        .unwrap()
        .lines()
        .last()
        .unwrap()
        .to_string();
    assert_eq!(
        last_row.split(',').nth(2).unwrap().parse::<f64>().unwrap(),
        final_y
    );
    // The script gives each type a known liquid volume; LIGGGHTS counted each type in the bin.
    let last = liggghts.last().unwrap();
    let expected = 1000.0
        * (last.n[0] as f64 * 1.5e-9 + last.n[1] as f64 * 2.0e-9 + last.n[2] as f64 * 2.5e-9);
    let liquid_row = std::fs::read_to_string(out.join("liquid.csv"))
        .unwrap()
        .lines()
        .last()
        .unwrap()
        .to_string();
    let in_bin: f64 = liquid_row.split(',').nth(3).unwrap().parse().unwrap();
    assert!(
        (in_bin - expected).abs() <= 1e-14 * expected,
        "{in_bin} vs {expected}"
    );
    assert_eq!(summary["classes"].as_array().unwrap().len(), 3);
    assert_eq!(
        summary["walls"],
        serde_json::json!(["floor", "ramp", "walls"])
    );
    let csv = std::fs::read_to_string(out.join("fraction_retained.csv")).unwrap();
    assert!(csv.starts_with("time,step,Y,Y type 1,Y type 2,Y type 3,Y undersize\n"));
    let liquid = std::fs::read_to_string(out.join("liquid.csv")).unwrap();
    assert!(liquid.starts_with(
        "time,step,particles above bin,particles in bin,wall floor,wall ramp,wall walls\n"
    ));
}

#[test]
fn compare_two_runs_and_a_run_with_itself() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    ok(&post(&runs().serial, &a, &[]));
    let final_a = json(a.join("summary.json"))["characteristics"]["final_y"]
        .as_f64()
        .unwrap();
    assert!((final_a - counts(&runs().serial).last().unwrap().y).abs() < 1e-13);
    ok(&post(&runs().ranks2, &b, &[]));
    let same = dir.path().join("same");
    let table = ok(&wetdem(&[
        "compare",
        a.to_str().unwrap(),
        a.to_str().unwrap(),
        "--out",
        same.to_str().unwrap(),
    ]));
    assert!(table.contains("max |dY|"), "{table}");
    let c = json(same.join("compare.json"));
    for curve in c["curves"].as_array().unwrap() {
        assert_eq!(curve["max_abs"], 0.0);
        assert_eq!(curve["rms"], 0.0);
    }
    let out = dir.path().join("ab");
    ok(&wetdem(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    let c = json(out.join("compare.json"));
    let y = c["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["curve"] == "Y")
        .unwrap();
    // the serial and the 2-rank runs are different simulations: their curves differ, and the
    // reported maximum is the largest |dY| of the written samples
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    let max = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap().abs())
        .fold(0.0, f64::max);
    assert!(max > 0.0);
    assert_eq!(y["max_abs"].as_f64().unwrap(), max);
    let final_b = json(b.join("summary.json"))["characteristics"]["final_y"]
        .as_f64()
        .unwrap();
    let d = c["numbers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == "final Y")
        .unwrap();
    assert_eq!(d["difference"].as_f64().unwrap(), final_b - final_a);
    assert!(out.join("compare.png").is_file());
}

#[test]
fn bad_input_gives_clear_errors_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let err = |o: Output| {
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let broken = dir.path().join("dump7.txt");
    std::fs::write(&broken, "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n2\n").unwrap();
    let e = err(wetdem(&[
        "post",
        broken.to_str().unwrap(),
        "--bin-below",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        e.contains("dump7.txt: line 4") && e.contains("BOX BOUNDS"),
        "{e}"
    );
    assert!(!out.exists(), "nothing written for a failed read");
    let e = err(wetdem(&["post", "/no/such/dump.txt", "--bin-below", "0.1"]));
    assert!(
        e.contains("/no/such/dump.txt") && e.contains("no such file"),
        "{e}"
    );
    let text = runs().serial.join("text");
    let e = err(wetdem(&[
        "post",
        text.to_str().unwrap(),
        "--bin-flag",
        "v_nothere",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        e.contains("field `v_nothere`") && e.contains("has no column"),
        "{e}"
    );
    let e = err(wetdem(&[
        "post",
        text.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(e.contains("--bin-below"), "{e}");
    // A bin wall that no mesh dump names: refused, whether mesh dumps are given or not.
    let meshes: Vec<String> = dump_files(&runs().serial.join("mesh"), "vtk")
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let bin_wall = ["--wall-liquid", "area", "--bin-wall", "bin"];
    let with_meshes = [
        &bin_wall[..],
        &meshes.iter().map(String::as_str).collect::<Vec<_>>(),
    ]
    .concat();
    for (extra, says) in [
        (&bin_wall[..], "no mesh dumps among the inputs"),
        (&with_meshes[..], "walls: floor, ramp, walls"),
    ] {
        let e = err(post(&runs().serial, &out, extra));
        assert!(e.contains("--bin-wall `bin`") && e.contains(says), "{e}");
        assert!(!out.exists(), "nothing written for a bin wall not found");
    }
    let e = err(wetdem(&[
        "post",
        text.to_str().unwrap(),
        "--bin-below",
        "0.03",
        "--density",
        "0",
    ]));
    assert!(e.contains("--density must be a positive number"), "{e}");
    let e = err(wetdem(&[
        "compare",
        dir.path().to_str().unwrap(),
        dir.path().to_str().unwrap(),
    ]));
    assert!(e.contains("fraction_retained.csv"), "{e}");
}

/// The files of `dir` by name, with their bytes.
fn files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| e.unwrap())
                .map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    (name, std::fs::read(e.path()).unwrap())
                })
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn a_post_killed_at_any_moment_leaves_each_output_whole_or_absent_and_a_rerun_completes() {
    let dir = tempfile::tempdir().unwrap();
    let run = &runs().serial;
    let reference = dir.path().join("reference");
    let started = std::time::Instant::now();
    ok(&post(run, &reference, &[]));
    let whole = files(&reference);
    let took = started.elapsed();
    assert!(
        [
            "fraction_retained.csv",
            "fraction_retained.png",
            "summary.json"
        ]
        .iter()
        .all(|f| whole.contains_key(*f)),
        "{:?}",
        whole.keys()
    );
    for k in 0..12 {
        let out = dir.path().join(format!("killed-{k}"));
        let mut child = post_command(run, &out, &[])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Moments from the reading to the end of the writing, densest where the files are written.
        std::thread::sleep(took.mul_f64(0.3 + 0.06 * k as f64));
        child.kill().unwrap();
        child.wait().unwrap();
        for (name, bytes) in files(&out) {
            if name.starts_with(".partial-") {
                continue;
            }
            assert!(
                whole.get(&name) == Some(&bytes),
                "kill {k}: {name} is not the complete output"
            );
        }
        ok(&post(run, &out, &[]));
        assert_eq!(files(&out), whole, "kill {k}: the rerun's outputs");
    }
}
