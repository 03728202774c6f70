//! Screening in Debian's LIGGGHTS: the case directory a scene becomes, the committed example, and
//! a short run of the built-in scene in both engines from the same start.

use std::path::{Path, PathBuf};
use wetdem::dem::scene::Scene;
use wetdem::liggghts_case::Case;

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("liggghts_inputs/screen")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(files(&path));
        } else {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// `liggghts_inputs/screen/` is what the generator writes for the built-in scene now.
#[test]
fn the_committed_example_is_the_built_in_scene_s_case() {
    let dir = tempfile::tempdir().unwrap();
    let fresh = dir.path().join("screen");
    Case::of(&Scene::builtin()).unwrap().write(&fresh).unwrap();
    let (a, b) = (files(&example()), files(&fresh));
    let rel = |root: &Path, v: &[PathBuf]| -> Vec<PathBuf> {
        v.iter()
            .map(|p| p.strip_prefix(root).unwrap().to_path_buf())
            .collect()
    };
    assert_eq!(rel(&example(), &a), rel(&fresh, &b), "the same files");
    for (x, y) in a.iter().zip(&b) {
        assert!(
            std::fs::read(x).unwrap() == std::fs::read(y).unwrap(),
            "{} differs from what `wetdem screen --write-case` writes now: regenerate it",
            x.display()
        );
    }
}

/// What LIGGGHTS cannot run is refused with the field named, and nothing is written.
#[test]
fn a_scene_liggghts_cannot_run_is_refused_before_writing() {
    let text = wetdem::dem::scene::BUILTIN.replace("release = 0.08", "release = 5.0");
    let scene = Scene::parse(&text, "late.toml").unwrap();
    let e = Case::of(&scene).err().unwrap().to_string();
    assert!(e.starts_with("field `run.release`"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("late.toml"), &text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_wetdem"))
        .args(["screen", "--write-case"])
        .arg(dir.path().join("case"))
        .arg(dir.path().join("late.toml"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("field `run.release`"), "{stderr}");
    assert!(!dir.path().join("case").exists(), "nothing half-written");
}

#[test]
fn the_case_splits_ruptured_bridges_as_the_scene_says() {
    let exact_split = wetdem::dem::scene::BUILTIN
        .replace("transfer = \"parabola\"", "transfer = \"young-laplace\"");
    let scene = Scene::parse(&exact_split, "split.toml").unwrap();
    let script = Case::of(&scene).unwrap().script;
    assert!(script.contains("transfer young-laplace"), "{script}");
    let scene = Scene::parse(wetdem::dem::scene::BUILTIN, "default.toml").unwrap();
    // The default split is the fix's default: the committed example does not spell it out.
    let script = Case::of(&scene).unwrap().script;
    assert!(!script.contains("transfer parabola") && !script.contains("transfer young"));
}

#[cfg(wetdem_liggghts)]
mod liggghts_support;
#[cfg(wetdem_liggghts)]
mod run_outputs;

#[cfg(wetdem_liggghts)]
mod in_liggghts {
    use super::liggghts_support::{assert_ledger_balanced, read_dump, read_dumps, thermo};
    use std::path::Path;
    use std::process::Command;
    use wetdem::dem::scene::{Scene, BUILTIN};
    use wetdem::liggghts_case::Case;

    /// The built-in scene shortened to its first 0.03 s, the plate pulled out at 0.01 s.
    fn short_scene(dir: &std::path::Path) -> std::path::PathBuf {
        let text = BUILTIN
            .replace("duration = 1.2", "duration = 0.03")
            .replace("release = 0.08", "release = 0.01")
            .replace("dump_interval = 0.05", "dump_interval = 0.005")
            .replace("vtk = true", "vtk = false")
            .replace("natural_geometry = true", "natural_geometry = false");
        Scene::parse(&text, "short.toml").expect("a valid scene");
        let path = dir.join("short.toml");
        std::fs::write(&path, text).unwrap();
        path
    }

    /// `wetdem ARGS` in `dir`: whether it succeeded, and its stdout and stderr.
    fn wetdem_status(dir: &std::path::Path, args: &[&str]) -> (bool, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_wetdem"))
            .current_dir(dir)
            .args(args)
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        (out.status.success(), text)
    }

    fn wetdem(dir: &std::path::Path, args: &[&str]) -> String {
        let (ok, text) = wetdem_status(dir, args);
        assert!(ok, "wetdem {args:?} failed:\n{text}");
        text
    }

    /// Both engines run the short scene from the same start: while the charge falls freely
    /// (the first 5 ms) they agree to rounding; LIGGGHTS's ledger balances through the plate's
    /// removal; both write the same files with the same columns.
    #[test]
    fn both_engines_run_the_same_scene_from_the_same_start() {
        let dir = tempfile::tempdir().unwrap();
        let scene = short_scene(dir.path());
        let scene = scene.to_str().unwrap();
        wetdem(
            dir.path(),
            &["screen", scene, "--out", "native", "--threads", "1"],
        );
        let log = wetdem(
            dir.path(),
            &["screen", scene, "--engine", "liggghts", "--out", "lig"],
        );
        assert!(log.contains("wall 'feed_plate' was removed"), "{log}");

        let sample = 1469;
        let native = &read_dump(
            &dir.path()
                .join(format!("native/dump/particles_{sample}.liggghts")),
        )[0];
        let lig = &read_dump(
            &dir.path()
                .join(format!("lig/case/post/samples/samples_{sample}.liggghts")),
        )[0];
        assert_eq!(native.rows.len(), 404);
        assert_eq!(lig.rows.len(), 404);
        // Spheres more than a diameter above the plate at the start fall freely for these 5 ms:
        // the engines agree to rounding. The lowest layer meets the vibrating plate, which
        // LIGGGHTS moves by its velocity times dt (viblin), not by the exact stroke: there they
        // differ by about A w dt / 2 = 5e-7 m.
        let plate = Scene::builtin().file.apparatus.geometry.feed_plate_z();
        let start = &read_dump(&dir.path().join("native/dump/particles_0.liggghts"))[0];
        let (mut free, mut touched): (f64, f64) = (0.0, 0.0);
        let mut falling = 0;
        for ((a, b), s) in native.rows.iter().zip(&lig.rows).zip(&start.rows) {
            assert_eq!(a[0], b[0], "same atoms in id order");
            let d = ["x", "y", "z"]
                .iter()
                .map(|c| (a[native.col(c)] - b[lig.col(c)]).abs())
                .fold(0.0, f64::max);
            if s[start.col("z")] > plate + 0.015 {
                falling += 1;
                free = free.max(d);
            } else {
                touched = touched.max(d);
            }
        }
        assert!(falling > 100, "only {falling} spheres fell freely");
        assert!(free < 1e-12, "free fall differs by {free:e} m");
        assert!(
            touched < 2e-6,
            "on the plate the engines differ by {touched:e} m"
        );
        for row in thermo(&log, "Step") {
            let (total, added) = (row[8], row[9]);
            assert!(
                (total - added).abs() <= 1e-10 * added,
                "step {}: ledger {total:e} != put in {added:e}",
                row[0]
            );
        }
        for file in ["fraction_retained.csv", "liquid.csv", "counts.csv"] {
            let header = |run: &str| {
                std::fs::read_to_string(dir.path().join(run).join(file))
                    .unwrap()
                    .lines()
                    .next()
                    .unwrap()
                    .to_string()
            };
            assert_eq!(header("native"), header("lig"), "{file}: one schema");
        }
        let header = std::fs::read_to_string(dir.path().join("lig/fraction_retained.csv")).unwrap();
        assert!(
            header.starts_with("time,step,Y,Y small,Y near-mesh,Y large,Y undersize"),
            "{header}"
        );
        // Y (eq. 44) keeps the liquid on the walls outside the bin, their shares of the bridges
        // they hold included: 1 until a sphere reaches the bin, in both engines, though the
        // charge holds bridges to the feed plate from its first milliseconds.
        for run in ["native", "lig"] {
            let run_dir = dir.path().join(run);
            let (_, retained) = super::run_outputs::table(&run_dir, "fraction_retained.csv");
            let checked = super::run_outputs::samples_before_any_pass(&run_dir);
            for y in &retained[..checked] {
                assert!(
                    (y[2] - 1.0).abs() <= 1e-12,
                    "{run}: Y = {} at t = {} s, before any sphere passed",
                    y[2],
                    y[0]
                );
            }
            assert!(
                checked >= 3,
                "{run}: {checked} samples before the first pass"
            );
        }
    }

    /// `capillary = "young-laplace"` and `rupture = "young-laplace"` in both engines on the
    /// screening scene: the case's fix line names the classes' radii, LIGGGHTS builds its
    /// tables from them and its ledger balances, and no bridge in either engine falls outside
    /// the tables.
    #[test]
    fn the_exact_law_runs_in_both_engines_on_the_screening_case() {
        let dir = tempfile::tempdir().unwrap();
        let scene = short_scene(dir.path());
        let text = std::fs::read_to_string(&scene)
            .unwrap()
            .replace(
                "capillary = \"rabinovich\"",
                "capillary = \"young-laplace\"",
            )
            .replace("rupture = \"auto\"", "rupture = \"young-laplace\"")
            .replace("duration = 0.03", "duration = 0.015");
        assert!(
            text.contains("capillary = \"young-laplace\"")
                && text.contains("rupture = \"young-laplace\"")
        );
        std::fs::write(&scene, text).unwrap();
        let scene = scene.to_str().unwrap();
        let native = wetdem(dir.path(), &["screen", scene, "--out", "native"]);
        let liggghts = wetdem(
            dir.path(),
            &["screen", scene, "--engine", "liggghts", "--out", "liggghts"],
        );
        let input = std::fs::read_to_string(dir.path().join("liggghts/case/in.screen")).unwrap();
        assert!(
            input.contains("capillary young-laplace")
                && input.contains("rupture young-laplace")
                && input.contains("radii 2.5e-3 3.5e-3 5e-3"),
            "{input}"
        );
        for log in [&native, &liggghts] {
            assert!(!log.contains("fit range"), "{log}");
        }
        let rows = thermo(&liggghts, "Step");
        assert!(rows.len() > 2);
        assert_ledger_balanced(&rows, "LIGGGHTS");
    }

    /// The short scene on one and on two MPI ranks: the same samples while no sphere has three
    /// contacts (LIGGGHTS sums its own contact forces in neighbour-list order, which differs
    /// between rank counts), the ledger balanced on both.
    #[test]
    fn one_and_two_ranks_run_the_screening_case_alike() {
        let dir = tempfile::tempdir().unwrap();
        let scene = short_scene(dir.path());
        let scene = scene.to_str().unwrap();
        let mut logs = Vec::new();
        for (out, np) in [("np1", "1"), ("np2", "2")] {
            logs.push(wetdem(
                dir.path(),
                &[
                    "screen", scene, "--engine", "liggghts", "--np", np, "--out", out,
                ],
            ));
        }
        let samples = |out: &str| read_dumps(&dir.path().join(out).join("case/post/samples"));
        let (one, two) = (samples("np1"), samples("np2"));
        assert_eq!(one.len(), two.len());
        let first = (&one[1], &two[1]);
        assert_eq!(first.0.step, 1469);
        assert_eq!(
            first.0.rows, first.1.rows,
            "step 1469 differs between 1 and 2 ranks"
        );
        for log in &logs {
            let rows = thermo(log, "Step");
            assert!(rows.len() > 5);
            assert_ledger_balanced(&rows, "np 1 and np 2");
        }
    }

    /// A wet screening case stopped after one of its restart files continues from it with
    /// `--resume`. LIGGGHTS gives back the moving meshes where the stroke had taken them, the
    /// wall contacts, the bridges and every liquid: the sample of the restart step is written
    /// again bit for bit, the bridge counts and the ledger match the run never stopped, and the
    /// spheres stay within rounding grown over one sample interval (after a restart LIGGGHTS
    /// sums the forces in another order, so the two runs then part as any two runs that differ
    /// in the last bit).
    #[test]
    fn a_stopped_case_resumes_from_its_restart_file_in_mid_screening() {
        let dir = tempfile::tempdir().unwrap();
        let text = BUILTIN
            .replace("duration = 1.2", "duration = 0.12")
            .replace(
                "dump_interval = 0.05",
                "dump_interval = 0.02\nrestart_interval = 0.02",
            )
            .replace("vtk = true", "vtk = false")
            .replace("natural_geometry = true", "natural_geometry = false");
        std::fs::write(dir.path().join("s.toml"), text).unwrap();
        let screen = ["screen", "s.toml", "--engine", "liggghts", "--out"];
        let whole = wetdem(dir.path(), &[&screen[..], &["whole"]].concat());

        // Stopped one sample after its last restart (the sample proves the restart complete):
        // later samples and dumps never written.
        let case = dir.path().join("whole/case");
        let step_of = |path: &Path| -> u64 {
            let name = path.file_name().unwrap().to_str().unwrap();
            name.trim_start_matches(|c: char| !c.is_ascii_digit())
                .split(|c: char| !c.is_ascii_digit())
                .next()
                .unwrap()
                .parse()
                .unwrap()
        };
        let restarts: Vec<u64> = std::fs::read_dir(case.join("restart"))
            .unwrap()
            .map(|e| step_of(&e.unwrap().path()))
            .collect();
        let stop = *restarts.iter().max().unwrap();
        let release = 23499;
        assert!(
            restarts.len() >= 2 && restarts.iter().all(|&s| s > release),
            "{restarts:?}"
        );
        let stopped = dir.path().join("stopped/case");
        copy_before(&case, &stopped, stop + 1469, false, &step_of);
        let resumed = wetdem(
            dir.path(),
            &[&screen[..], &["stopped", "--resume"]].concat(),
        );
        assert!(resumed.contains(&format!("from step {stop}")), "{resumed}");

        let samples = |root: &Path| read_dumps(&root.join("post/samples"));
        let (a, b) = (samples(&case), samples(&stopped));
        assert_eq!(a.len(), b.len());
        let at = |frames: &[super::liggghts_support::Frame], step: u64| {
            frames.iter().find(|f| f.step == step).unwrap().rows.clone()
        };
        assert_eq!(at(&a, stop), at(&b, stop), "the restart's sample, again");
        let next = stop + 1469;
        let (x, y) = (at(&a, next), at(&b, next));
        assert_eq!(x.len(), y.len());
        let apart = x
            .iter()
            .zip(&y)
            .flat_map(|(p, q)| (2..5).map(move |k| (p[k] - q[k]).abs()))
            .fold(0.0, f64::max);
        // A thousandth of the skin: the runs have not parted yet.
        assert!(apart < 1e-6, "{apart} m apart one sample after the restart");

        // step atoms ke f_wet[1..7]: bridges (particles, walls), and the ledger (f_wet[6]
        // against f_wet[7]) as the run never stopped wrote them.
        let rows = |log: &str| -> Vec<Vec<f64>> {
            thermo(log, "Step")
                .into_iter()
                .filter(|r| r[0] as u64 > stop)
                .collect()
        };
        let (w, r) = (rows(&whole), rows(&resumed));
        assert!(!r.is_empty() && r[0][0] as u64 == next, "{resumed}");
        let same = w.iter().find(|row| row[0] == r[0][0]).unwrap();
        assert_eq!((same[1], same[3], same[4]), (r[0][1], r[0][3], r[0][4]));
        for row in &r {
            let reference = w.iter().find(|x| x[0] == row[0]).unwrap();
            assert_eq!(row[8], reference[8], "liquid removed at step {}", row[0]);
        }
        assert_ledger_balanced(&r, "resumed");

        // Killed while writing its last restart: that file cut short, no later sample. The
        // resume sets it aside and goes on from the restart before, to the end.
        let cut = dir.path().join("cut/case");
        copy_before(&case, &cut, stop, false, &step_of);
        let last = cut.join(format!("restart/screen.{stop}.restart"));
        let bytes = std::fs::read(&last).unwrap();
        std::fs::write(&last, &bytes[..bytes.len() / 2]).unwrap();
        let before = restarts
            .iter()
            .copied()
            .filter(|&s| s < stop)
            .max()
            .unwrap();
        let resumed = wetdem(dir.path(), &[&screen[..], &["cut", "--resume"]].concat());
        assert!(
            resumed.contains(&format!("restart file of step {stop} has no later sample"))
                && resumed.contains(&format!("from step {before}")),
            "{resumed}"
        );
        assert!(cut
            .join(format!("restart/unproven.screen.{stop}.restart"))
            .is_file());
        let (w, r) = (thermo(&whole, "Step"), thermo(&resumed, "Step"));
        assert_eq!(r.last().unwrap()[0], w.last().unwrap()[0], "to the end");
        assert_ledger_balanced(&r, "resumed past the cut restart");
    }

    /// LIGGGHTS's own switches work as with the liggghts executable, `-screen none` included,
    /// which crashes Debian's liggghts itself on the case's meshes: the run is silent and ends
    /// with its dumps written.
    #[test]
    fn liggghts_switches_run_the_case_silently() {
        let dir = tempfile::tempdir().unwrap();
        let scene = short_scene(dir.path());
        let scene = scene.to_str().unwrap();
        wetdem(dir.path(), &["screen", scene, "--write-case", "case"]);
        let case = dir.path().join("case");
        let out = wetdem(
            &case,
            &[
                "liggghts",
                "-echo",
                "none",
                "-log",
                "none",
                "-screen",
                "none",
                "-in",
                "in.screen",
            ],
        );
        assert!(
            !out.contains("Loop time"),
            "the screen was not silenced:\n{out}"
        );
        assert!(!case.join("log.liggghts").exists(), "-log none wrote a log");
        assert!(
            std::fs::read_dir(case.join("dump")).unwrap().count() > 1,
            "no dumps written"
        );
    }

    /// LIGGGHTS refuses every run whose smallest atom type in use is not 1, so the case
    /// declares type 1 and screening goes on once the whole smallest class has passed and
    /// left. Here that class is deleted at the start: the case runs to its end, its ledger
    /// balanced; without the declaration it stops at its first run.
    #[test]
    fn the_case_runs_on_once_the_smallest_class_has_left() {
        let dir = tempfile::tempdir().unwrap();
        let scene = short_scene(dir.path());
        let scene = scene.to_str().unwrap();
        wetdem(
            dir.path(),
            &[
                "screen",
                scene,
                "--engine",
                "liggghts",
                "--write-case",
                "case",
            ],
        );
        let case = dir.path().join("case");
        let script = std::fs::read_to_string(case.join("in.screen")).unwrap();
        let read = "read_data start.data\n";
        let emptied = script.replacen(
            read,
            &format!("{read}group smallest type 1\ndelete_atoms group smallest compress no\n"),
            1,
        );
        assert_ne!(emptied, script);
        let undeclared: String = emptied
            .lines()
            .filter(|l| !l.contains("smallest_class"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(emptied.lines().count(), undeclared.lines().count() + 2);
        std::fs::write(case.join("in.emptied"), &emptied).unwrap();
        std::fs::write(case.join("in.undeclared"), &undeclared).unwrap();

        let (ran, text) = wetdem_status(&case, &["liggghts", "in.undeclared"]);
        assert!(!ran, "{text}");
        assert!(text.contains("Atom types must start from 1"), "{text}");

        let log = wetdem(&case, &["liggghts", "in.emptied"]);
        let rows = thermo(&log, "Step");
        let text = std::fs::read_to_string(scene).unwrap();
        let schedule = Case::of(&Scene::parse(&text, scene).unwrap())
            .unwrap()
            .schedule;
        assert_eq!(
            rows.last().unwrap()[0],
            schedule.total_steps as f64,
            "{log}"
        );
        for row in &rows {
            assert!(
                row[1] > 100.0 && row[1] < 404.0,
                "atoms at step {}: {}",
                row[0],
                row[1]
            );
        }
        assert_ledger_balanced(&rows, "without the smallest class");
    }

    /// `from` copied into `to` as a run stopped at `stop` leaves it: no output or restart file
    /// of a later step.
    fn copy_before(
        from: &Path,
        to: &Path,
        stop: u64,
        stepped: bool,
        step_of: &dyn Fn(&Path) -> u64,
    ) {
        std::fs::create_dir_all(to).unwrap();
        for entry in std::fs::read_dir(from).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap();
            let target = to.join(name);
            if path.is_dir() {
                let stepped = stepped || ["post", "dump", "restart"].iter().any(|d| name == *d);
                copy_before(&path, &target, stop, stepped, step_of);
            } else if !stepped || step_of(&path) <= stop {
                std::fs::copy(&path, &target).unwrap();
            }
        }
    }

    /// A small wet screening run in both engines on the same meshes, three seeds each (each seed
    /// its own jittered charge, one start for both engines): 162 spheres, the plate pulled out at
    /// 0.01 s, 0.6 s, 10 steps per contact time. The engines' mean fraction retained differs by
    /// less than the seed-to-seed spread (max and RMS, as `wetdem compare` judges it), and every
    /// liquid ledger balances to 1e-10.
    #[test]
    fn both_engines_screen_alike_within_the_seed_spread() {
        let dir = tempfile::tempdir().unwrap();
        let base = BUILTIN
            .replace("scale = 0.1", "scale = 0.04")
            .replace("duration = 1.2", "duration = 0.6")
            .replace("release = 0.08", "release = 0.01")
            .replace("steps_per_contact = 20", "steps_per_contact = 10")
            .replace("dump_interval = 0.05", "dump_interval = 0.0")
            .replace("vtk = true", "vtk = false")
            .replace("natural_geometry = true", "natural_geometry = false");
        let seeds = [1, 2, 3];
        let runs: Vec<(String, Vec<String>)> = seeds
            .iter()
            .flat_map(|seed| {
                let text = base.replace("seed = 1", &format!("seed = {seed}"));
                let scene = Scene::parse(&text, "small.toml").expect("a valid scene");
                assert_eq!(scene.counts().iter().sum::<usize>(), 162);
                let path = dir.path().join(format!("s{seed}.toml"));
                std::fs::write(&path, text).unwrap();
                let path = path.to_str().unwrap().to_string();
                [
                    (
                        format!("native-s{seed}"),
                        path.clone(),
                        vec!["--threads", "1"],
                    ),
                    (format!("lig-s{seed}"), path, vec!["--engine", "liggghts"]),
                ]
            })
            .map(|(out, scene, extra)| {
                let mut args = vec!["screen".to_string(), scene, "--out".into(), out.clone()];
                args.extend(extra.iter().map(|a| a.to_string()));
                (out, args)
            })
            .collect();
        let logs: Vec<(String, String)> = std::thread::scope(|scope| {
            let handles: Vec<_> = runs
                .iter()
                .map(|(out, args)| {
                    scope.spawn(|| {
                        let args: Vec<&str> = args.iter().map(String::as_str).collect();
                        (out.clone(), wetdem(dir.path(), &args))
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (out, log) in &logs {
            if out.starts_with("lig") {
                let rows = thermo(log, "Step");
                assert!(rows.len() > 10, "{out}: {} thermo rows", rows.len());
                assert_ledger_balanced(&rows, out);
            } else {
                let summary =
                    std::fs::read_to_string(dir.path().join(out).join("summary.txt")).unwrap();
                let drift: f64 = summary
                    .split("ledger drift at most ")
                    .nth(1)
                    .and_then(|t| t.split_whitespace().next())
                    .and_then(|t| t.parse().ok())
                    .unwrap_or_else(|| panic!("{out}: no ledger in summary.txt"));
                assert!(drift <= 1e-10, "{out}: ledger drift {drift:e}");
            }
        }
        let group = |engine: &str| seeds.map(|s| format!("{engine}-s{s}"));
        let mut args = vec!["compare".to_string()];
        args.extend(group("lig"));
        args.push("--against".into());
        args.extend(group("native"));
        args.extend(["--out".into(), "compared".into()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let table = wetdem(dir.path(), &args);
        let report: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("compared/ensemble.json")).unwrap(),
        )
        .unwrap();
        let total = report["curves"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["curve"] == "Y")
            .expect("the total fraction retained is compared");
        // Screening has begun: the charge's mean Y has fallen well below 1 in both engines.
        let final_y = |run: &str| -> f64 {
            let summary: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(dir.path().join(run).join("summary.json")).unwrap(),
            )
            .unwrap();
            summary["characteristics"]["final_y"].as_f64().unwrap()
        };
        for engine in ["lig", "native"] {
            let mean = group(engine).iter().map(|r| final_y(r)).sum::<f64>() / 3.0;
            assert!(
                mean < 0.95,
                "{engine}: mean final Y {mean}: little screened\n{table}"
            );
        }
        assert_eq!(total["within_spread"], true, "{table}");
    }
}
