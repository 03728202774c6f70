//! `wetdem campaign` on a reduced campaign (two cases, a fiftieth of the charge, 0.05 s after
//! the release): the runs, the summary, the resume after a kill mid-run, runs at once, and bad
//! input.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const REDUCED: [&str; 8] = [
    "--cases",
    "1,2",
    "--seeds",
    "1",
    "--duration",
    "0.05",
    "--scale",
    "0.02",
];

/// The reduced campaign into `out`, with `extra` arguments.
fn campaign(out: &Path, extra: &[&str]) -> Command {
    campaign_of(&REDUCED, out, extra)
}

/// `wetdem campaign` with these arguments into `out`.
fn campaign_of(args: &[&str], out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wetdem"));
    c.arg("campaign")
        .args(args)
        .arg("--out")
        .arg(out)
        .args(extra);
    c
}

fn ok(output: Output) -> String {
    let log = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "{log}");
    log
}

/// The summary's rows as maps from column to value.
fn summary(out: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let text = std::fs::read_to_string(out.join("summary-native.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .map(|h| h.to_string())
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// The summary's liquid groups against the engine's own tally of them at the end
/// (`liquid_groups.csv`, the collected spheres' liquid included): the dumps miss only the walls'
/// shares of wall bridges, so the two differ by less than the liquid in bridges. The engine's
/// fraction collected.
fn groups_match_the_engine(run: &Path, groups: &[f64]) -> f64 {
    let text = std::fs::read_to_string(run.join("liquid_groups.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let last: Vec<f64> = lines
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let value = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    let total = value("total");
    let engine = [
        "feed_side_outlet",
        "screen_and_material",
        "collected_and_bin",
    ]
    .map(|g| value(g) / total);
    let bound = value("bridges") / total + 1e-12;
    for (g, e) in groups.iter().zip(engine) {
        assert!((g - e).abs() <= bound, "{groups:?} against {engine:?}");
    }
    engine[2]
}

/// Fig. 14's third group holds the liquid the spheres carried into the collecting bin, though
/// the engines take those spheres out of the run: the moist case 0.6 s after the release.
#[test]
fn the_liquid_of_the_collected_spheres_counts_with_the_fines() {
    let out = tempfile::tempdir().unwrap();
    let args = [
        "--cases",
        "2",
        "--seeds",
        "1",
        "--duration",
        "0.6",
        "--scale",
        "0.02",
    ];
    ok(campaign_of(&args, out.path(), &[]).output().unwrap());
    let row = &summary(out.path())[0];
    let groups: Vec<f64> = [
        "liquid_feed_side_outlet",
        "liquid_screen_and_coarse",
        "liquid_fines_and_bin",
    ]
    .iter()
    .map(|c| row[*c].parse().unwrap())
    .collect();
    let collected = groups_match_the_engine(&out.path().join("native/case02-s1"), &groups);
    assert!(collected > 0.01, "some liquid collected: {groups:?}");
}

#[test]
fn a_reduced_campaign_runs_every_case_resumes_a_killed_run_and_runs_at_once_bit_identical() {
    let work = tempfile::tempdir().unwrap();
    let (whole, stopped) = (work.path().join("whole"), work.path().join("stopped"));
    let log = ok(campaign(&whole, &["--checkpoint-every", "0"])
        .output()
        .unwrap());
    assert!(log.contains("run 2 of 2: case 2 seed 1"), "{log}");
    let rows = summary(&whole);
    assert_eq!(rows.len(), 2);
    for (row, moist) in rows.iter().zip([false, true]) {
        let y: f64 = row["Y"].parse().unwrap();
        assert!(y > 0.0 && y <= 1.0, "{row:?}");
        let memory: f64 = row["peak_memory_mib"].parse().unwrap();
        assert!(memory > 1.0 && memory < 1e5, "{row:?}");
        assert_eq!(
            row["t_end_s"], "0.4",
            "0.35 s before the release and 0.05 s after"
        );
        let groups: Vec<f64> = [
            "liquid_feed_side_outlet",
            "liquid_screen_and_coarse",
            "liquid_fines_and_bin",
        ]
        .iter()
        .filter_map(|c| row[*c].parse().ok())
        .collect();
        if moist {
            assert_eq!(groups.len(), 3);
            assert!((groups.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{row:?}");
            groups_match_the_engine(&whole.join("native/case02-s1"), &groups);
        } else {
            assert!(groups.is_empty(), "a dry case has no liquid: {row:?}");
        }
    }

    // The figures: Fig. 10 the dry case only, Fig. 12 dry and wet of the one configuration,
    // each series from the release on.
    let figures = whole.join("figures-native");
    let series = |name: &str| -> std::collections::BTreeSet<String> {
        let rows: Vec<Vec<String>> = csv::Reader::from_path(figures.join(name))
            .unwrap()
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect();
        assert!(
            rows.iter()
                .all(|r| r[1].parse::<f64>().unwrap() >= 0.0 && r[4] == "1"),
            "{name}"
        );
        rows.into_iter().map(|r| r[0].clone()).collect()
    };
    let dry = series("fig10_dry.csv");
    assert!(
        dry.len() == 1 && dry.iter().all(|s| s.starts_with("case 1")),
        "{dry:?}"
    );
    let stem = "POM_5_7_10_mm_a_8_mm_A_1_mm";
    assert_eq!(series(&format!("fig12_{stem}.csv")).len(), 2);
    assert_eq!(
        series(&format!("fig13_{stem}.csv")).len(),
        4,
        "two classes of two cases"
    );
    // Fig. 14: the moist case only, its three groups summing to all the liquid.
    let liquid: Vec<Vec<String>> = csv::Reader::from_path(figures.join("fig14_liquid.csv"))
        .unwrap()
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    assert_eq!(liquid.len(), 3, "{liquid:?}");
    assert!(
        liquid.iter().all(|r| r[0] == "case 2" && r[4] == "1"),
        "{liquid:?}"
    );
    let sum: f64 = liquid.iter().map(|r| r[2].parse::<f64>().unwrap()).sum();
    assert!((sum - 1.0).abs() < 1e-12, "{liquid:?}");
    for png in [
        "fig10_dry.png",
        &format!("fig12_{stem}.png"),
        "fig14_liquid.png",
    ] {
        assert!(std::fs::metadata(figures.join(png)).unwrap().len() > 1000);
    }

    // The paper's checks: cases 1 and 2 are run, but 0.05 s after the release is too short
    // for any window of the paper's; cases not run are named.
    let checks = std::fs::read_to_string(whole.join("checks-native.md")).unwrap();
    assert!(
        checks.contains("Cases run: 1 (1 seeds), 2 (1 seeds)."),
        "{checks}"
    );
    let fig12a = checks
        .lines()
        .find(|l| l.contains("a small liquid amount (M = 5 %) reduces"))
        .unwrap();
    assert!(
        fig12a.contains("the runs end before t = 20 s") && fig12a.ends_with("| not run |"),
        "{fig12a}"
    );
    assert!(checks.contains("case 4 not run"), "{checks}");
    assert!(
        checks.contains("0 passed, 0 failed, 17 not run (of 17)."),
        "{checks}"
    );

    // Killed in the middle of its second run, then called again: the first run is kept and the
    // second resumes from its checkpoint.
    let mut child = campaign(&stopped, &["--checkpoint-every", "0.05", "--threads", "1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let second = stopped.join("native").join("case02-s1");
    let deadline = Instant::now() + Duration::from_secs(300);
    while !second.join("checkpoint.bin").exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the campaign ended before the second run's checkpoint"
        );
        assert!(Instant::now() < deadline);
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let log = ok(campaign(&stopped, &[]).output().unwrap());
    assert!(
        log.contains("1 finished before") && log.contains("resuming at t ="),
        "{log}"
    );
    // Both runs at once, a thread each, then the second on both: the same outputs as one after
    // the other.
    let at_once = work.path().join("at_once");
    let log = ok(campaign(
        &at_once,
        &["--jobs", "2", "--threads", "1", "--checkpoint-every", "0"],
    )
    .output()
    .unwrap());
    assert!(
        log.contains("run 1 of 2") && log.contains("run 2 of 2"),
        "{log}"
    );
    // The dry run ends first and leaves its thread to the wet one, mid-run.
    assert!(
        log.contains("case 2 seed 1: on 2 threads from t ="),
        "{log}"
    );
    for (other, how) in [(&stopped, "after the resume"), (&at_once, "with --jobs 2")] {
        for case in ["case01-s1", "case02-s1"] {
            for file in [
                "fraction_retained.csv",
                "liquid.csv",
                "counts.csv",
                "summary.json",
            ] {
                let read =
                    |dir: &Path| std::fs::read(dir.join("native").join(case).join(file)).unwrap();
                assert!(read(&whole) == read(other), "{case}/{file} differs {how}");
            }
        }
    }
    let strip = |rows: Vec<std::collections::BTreeMap<String, String>>| -> Vec<_> {
        rows.into_iter()
            .map(|mut r| {
                r.remove("run_time_s");
                r.remove("peak_memory_mib");
                r.remove("memory_half_way_mib");
                r.remove("memory_most_after_half_mib");
                r
            })
            .collect()
    };
    assert_eq!(strip(summary(&whole)), strip(summary(&stopped)));
    assert_eq!(strip(summary(&whole)), strip(summary(&at_once)));

    // Another duration under the same directory: refused by name, nothing of the runs lost.
    let before = std::fs::read(whole.join("summary-native.csv")).unwrap();
    let refused = Command::new(env!("CARGO_BIN_EXE_wetdem"))
        .args([
            "campaign",
            "--cases",
            "1,2",
            "--seeds",
            "1",
            "--duration",
            "0.06",
            "--scale",
            "0.02",
            "--out",
        ])
        .arg(&whole)
        .output()
        .unwrap();
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        message.contains("case01-s1/scene.toml") && message.contains("another scene"),
        "{message}"
    );
    assert_eq!(
        std::fs::read(whole.join("summary-native.csv")).unwrap(),
        before
    );
}

/// `--so-far` on a campaign under way: the run as far as its last checkpoint, whose rows are
/// those the run writes at its end; the finished run left alone, and the runs go on unchanged.
#[test]
fn so_far_shows_a_run_under_way_as_far_as_its_checkpoint() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("c");
    let args = [
        "--cases",
        "1,2",
        "--seeds",
        "1",
        "--duration",
        "0.6",
        "--scale",
        "0.02",
        "--threads",
        "1",
    ];
    let run = |extra: &[&str]| campaign_of(&args, &out, extra);
    let mut child = run(&["--checkpoint-every", "0.05"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let second = out.join("native").join("case02-s1");
    let so_far_file = out.join("so-far/native/case02-s1/fraction_retained.csv");
    let deadline = Instant::now() + Duration::from_secs(600);
    let (log, so_far) = loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the campaign ended before --so-far saw its second run under way"
        );
        assert!(Instant::now() < deadline);
        if second.join("checkpoint.bin").exists() {
            let log = ok(run(&["--so-far"]).output().unwrap());
            let so_far = std::fs::read_to_string(&so_far_file).unwrap_or_default();
            if so_far.lines().count() > 3 {
                break (log, so_far);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(
        log.contains("case 1 seed 1: finished") && log.contains("case 2 seed 1: to t ="),
        "{log}"
    );
    assert!(!out.join("so-far/native/case01-s1").exists());
    assert!(!second.join("summary.json").exists());
    ok(child.wait_with_output().unwrap());
    let whole = std::fs::read_to_string(second.join("fraction_retained.csv")).unwrap();
    let rows = so_far.lines().count();
    assert!(
        rows < whole.lines().count() && whole.lines().take(rows).eq(so_far.lines()),
        "so far, the first rows of the whole run: {so_far}"
    );
}

#[test]
fn an_unknown_case_is_refused_before_anything_is_written() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("c");
    let output = Command::new(env!("CARGO_BIN_EXE_wetdem"))
        .args(["campaign", "--cases", "1,19", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        message.contains("--cases") && message.contains("19"),
        "{message}"
    );
    assert!(!out.exists());
}
