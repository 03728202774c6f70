//! Whole screening runs of the native engine: thread-count independence and outputs.

mod run_outputs;

use wetdem::dem::scene::{Scene, BUILTIN};
use wetdem::screening::{run, Options, Outcome};

/// The built-in scene shrunk to a few dozen particles and a short time.
fn small_scene(moisture: f64, natural: bool) -> Scene {
    let text = BUILTIN
        .replace("scale = 0.1", "scale = 0.02")
        .replace("duration = 1.2", "duration = 0.08")
        .replace("release = 0.08", "release = 0.01")
        .replace("dump_interval = 0.05", "dump_interval = 0.04")
        .replace("percent = 5.0", &format!("percent = {moisture}"))
        .replace(
            "natural_geometry = true",
            &format!("natural_geometry = {natural}"),
        );
    Scene::parse(&text, "small").unwrap()
}

/// `scene` run on `threads` threads with its outputs in `dir`.
fn run_into(scene: &Scene, dir: &std::path::Path, threads: usize) -> Outcome {
    let opts = Options {
        out: Some(dir.to_path_buf()),
        threads,
        ..Options::default()
    };
    run(scene, &opts).unwrap()
}

fn files_of(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["dump", "vtk"] {
        let mut names: Vec<_> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        names.sort();
        out.extend(names.into_iter().map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        }));
    }
    for f in ["fraction_retained.csv", "liquid.csv"] {
        if let Ok(bytes) = std::fs::read(dir.join(f)) {
            out.push((f.to_string(), bytes));
        }
    }
    out
}

#[test]
fn one_and_two_threads_give_identical_outputs() {
    for (moisture, natural) in [(0.0, true), (5.0, true), (0.0, false)] {
        let scene = small_scene(moisture, natural);
        let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
        let mut results = Vec::new();
        for (threads, dir) in [1, 2].into_iter().zip(&dirs) {
            results.push(run_into(&scene, dir.path(), threads));
        }
        assert_eq!(results[0].final_positions, results[1].final_positions);
        assert_eq!(results[0].samples, results[1].samples);
        assert_eq!(results[0].liquid, results[1].liquid);
        assert_eq!(
            results[0].liquid.is_empty(),
            moisture == 0.0,
            "a dry run keeps no liquid"
        );
        let (a, b) = (files_of(dirs[0].path()), files_of(dirs[1].path()));
        assert!(a.len() >= 6);
        assert_eq!(a, b, "every output byte-identical");
        // The particles left the feed bin and moved.
        let moved = results[0].final_positions.iter().any(|(_, x)| x.z < 0.05);
        assert!(moved, "particles fell onto the screen");
    }
}

/// The dumps and VTK files are what the post-processor's LIGGGHTS readers read.
#[test]
fn dumps_and_vtk_read_back_through_the_liggghts_readers() {
    let scene = small_scene(5.0, true);
    let dir = tempfile::tempdir().unwrap();
    let outcome = run_into(&scene, dir.path(), 2);
    let last_step = outcome.steps;
    let dump = dir
        .path()
        .join("dump")
        .join(format!("particles_{last_step}.liggghts"));
    let snaps = wetdem::post::text::read_bytes(&std::fs::read(&dump).unwrap(), &dump).unwrap();
    assert_eq!(snaps.len(), 1);
    let table = &snaps[0].particles;
    assert_eq!(snaps[0].step, last_step);
    assert_eq!(table.rows(), outcome.final_positions.len());
    let (ids, xs) = (table.column("id").unwrap(), table.column("x").unwrap());
    for (k, (id, x)) in outcome.final_positions.iter().enumerate() {
        assert_eq!(ids[k], *id as f64);
        assert_eq!(xs[k], x.x, "full precision");
    }
    let liquid: f64 = table.column("liquid").unwrap().iter().sum();
    assert!((liquid - outcome.liquid.last().unwrap().particles).abs() <= 1e-12 * liquid);
    let vtk = dir
        .path()
        .join("vtk")
        .join(format!("particles_{last_step}.vtk"));
    let snap = wetdem::post::legacy::read(&vtk, &std::fs::read(&vtk).unwrap(), last_step).unwrap();
    assert_eq!(
        snap.particles.column("radius").unwrap().len(),
        outcome.final_positions.len()
    );
    let walls = dir
        .path()
        .join("vtk")
        .join(format!("walls_{last_step}.vtk"));
    let snap =
        wetdem::post::legacy::read(&walls, &std::fs::read(&walls).unwrap(), last_step).unwrap();
    assert!(snap.cells.column("liquid_film").is_some());
}

/// The built-in scene at `steps_per_contact` time steps per contact time, its first 20 ms.
fn run_at(steps_per_contact: f64) -> Result<(), wetdem::screening::RunError> {
    let text = BUILTIN
        .replace("duration = 1.2", "duration = 0.02")
        .replace(
            "steps_per_contact = 20",
            &format!("steps_per_contact = {steps_per_contact}"),
        );
    let scene = Scene::parse(&text, "coarse").unwrap();
    let opts = Options {
        out: None,
        threads: 2,
        ..Options::default()
    };
    run(&scene, &opts).map(|_| ())
}

#[test]
fn a_time_step_past_the_stable_limit_stops_the_run_at_the_first_deep_overlap() {
    use wetdem::dem::engine::{EngineError, OVERLAP_LIMIT};
    use wetdem::screening::RunError;
    // Velocity Verlet on a linear spring is stable for dt < 2 / omega, i.e. more than pi / 2
    // steps per contact time: half a step per contact time is far past it.
    let err = run_at(0.5).expect_err("a time step of twice the contact time must not run");
    let RunError::Engine(EngineError::Overlap { fraction, time, .. }) = &err else {
        panic!("expected an overlap error, got {err}");
    };
    assert!(*fraction > OVERLAP_LIMIT && *time < 0.015, "{err}");
    let message = err.to_string();
    assert!(message.contains("steps_per_contact") && message.contains("overlap by"));
    // Inside the limit (coarse, but stable) the same scene runs.
    run_at(2.0).expect("two steps per contact time are stable");
}

/// Every output file of a run directory (not its checkpoint or the scene's meshes), by name.
fn outputs_of(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = files_of(dir);
    for f in ["counts.csv", "liquid_groups.csv", "summary.json"] {
        out.push((f.to_string(), std::fs::read(dir.join(f)).unwrap()));
    }
    out
}

/// A native run killed with SIGKILL at a moment that varies from run to run, then resumed from
/// its checkpoint (on another number of threads), ends with the outputs of a run never
/// stopped, byte for byte; a checkpoint of another scene is refused by name.
#[test]
fn a_run_killed_at_any_moment_resumes_from_its_checkpoint_bit_identical() {
    use std::process::Command;
    use std::time::{Duration, Instant, SystemTime};
    let wetdem = env!("CARGO_BIN_EXE_wetdem");
    let work = tempfile::tempdir().unwrap();
    let text = BUILTIN
        .replace("scale = 0.1", "scale = 0.05")
        .replace("duration = 1.2", "duration = 0.5")
        .replace("dump_interval = 0.05", "dump_interval = 0.02");
    let scene = work.path().join("scene.toml");
    std::fs::write(&scene, &text).unwrap();
    let screen = |out: &str, extra: &[&str]| {
        let mut c = Command::new(wetdem);
        c.arg("screen")
            .arg(&scene)
            .arg("--out")
            .arg(work.path().join(out));
        c.args(extra);
        c
    };
    let whole = screen("whole", &["--threads", "1", "--checkpoint-every", "0"])
        .output()
        .unwrap();
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );

    let stopped = work.path().join("stopped");
    let mut child = screen("stopped", &["--threads", "2", "--checkpoint-every", "0.1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(300);
    while !stopped.join("checkpoint.bin").exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(Instant::now() < deadline);
        std::thread::sleep(Duration::from_millis(5));
    }
    let jitter = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos()
        % 400;
    std::thread::sleep(Duration::from_millis(jitter as u64));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before it was killed"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !stopped.join("summary.json").exists(),
        "killed before its end"
    );

    // The scene changed under the checkpoint: refused, and the checkpoint kept.
    let other = work.path().join("other.toml");
    std::fs::write(&other, text.replace("duration = 0.5", "duration = 0.6")).unwrap();
    let refused = Command::new(wetdem)
        .args([
            "screen",
            other.to_str().unwrap(),
            "--resume",
            "--out",
            stopped.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        message.contains("checkpoint.bin") && message.contains("another scene"),
        "{message}"
    );
    assert!(stopped.join("checkpoint.bin").exists());

    let resumed = screen("stopped", &["--threads", "1", "--resume"])
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{log}");
    assert!(log.contains("resuming at t ="), "{log}");
    assert!(
        !stopped.join("checkpoint.bin").exists(),
        "a finished run removes its checkpoint"
    );
    let (a, b) = (outputs_of(&work.path().join("whole")), outputs_of(&stopped));
    assert!(a.len() > 25);
    for ((name, x), (other, y)) in a.iter().zip(&b) {
        assert_eq!(name, other, "no file missing or left over after the resume");
        assert!(x == y, "{name} differs after the resume");
    }
    assert_eq!(a.len(), b.len());
}

/// `liquid.csv` (the post-processor's, both engines) is in kg throughout and accounts for every
/// drop: its particles hold their own liquid and their shares of their bridges, its walls
/// their films (the native ledger's wall volumes times the density) and their shares of their
/// bridges, and with the liquid the collected spheres took away they add up to all the liquid.
/// And Y (eq. 44) counts the liquid on the walls outside the bin as retained: while no sphere
/// has reached the bin, Y is 1 however much of the charge's liquid the walls hold.
#[test]
fn the_liquid_table_accounts_for_every_drop_and_y_keeps_the_walls_liquid() {
    let scene = small_scene(5.0, true);
    let density = scene.file.liquid.as_ref().unwrap().density;
    let dir = tempfile::tempdir().unwrap();
    let outcome = run_into(&scene, dir.path(), 1);
    let table = |name: &str| run_outputs::table(dir.path(), name);
    let (post_header, post_rows) = table("liquid.csv");
    let (native_header, native_rows) = table("liquid_groups.csv");
    let (post, native) = (post_rows.last().unwrap(), native_rows.last().unwrap());
    let native_value = |name: &str| native[native_header.iter().position(|h| h == name).unwrap()];
    let bridges = native_value("bridges") * density;
    let (mut on_walls, mut wet_walls) = (0.0, 0);
    for (k, name) in post_header.iter().enumerate() {
        let Some(wall) = name.strip_prefix("wall ") else {
            continue;
        };
        let film = native_value(&format!("wall_{wall}")) * density;
        assert!(
            post[k] >= film * (1.0 - 1e-12) && post[k] - film <= bridges * (1.0 + 1e-12),
            "{name}: {} against a film of {film}",
            post[k]
        );
        on_walls += post[k];
        wet_walls += (film > 0.0) as usize;
    }
    assert!(wet_walls >= 1, "{wet_walls} wet walls");
    let everything = post[2] + post[3] + on_walls + native_value("removed") * density;
    let total = native_value("total") * density;
    assert!(
        (everything - total).abs() <= 1e-12 * total,
        "{everything} against {total}"
    );
    let last = outcome.liquid.last().unwrap();
    assert!(post[2] + post[3] >= last.particles * density);
    // Y while nothing has passed.
    let (_, retained) = table("fraction_retained.csv");
    let before_any_pass = run_outputs::samples_before_any_pass(dir.path());
    let mut held_by_walls = 0.0_f64;
    for (y, liquid) in retained.iter().zip(&post_rows).take(before_any_pass) {
        assert!(
            (y[2] - 1.0).abs() <= 1e-12,
            "Y = {} at t = {} s",
            y[2],
            y[0]
        );
        held_by_walls = held_by_walls.max(liquid[4..].iter().sum());
    }
    assert!(
        held_by_walls > 0.0,
        "the walls got no liquid before the first sphere passed"
    );
}

/// The bridges' VTK files: lines between the two partners of every bridge, carrying its volume
/// and share, read back through the post-processor's VTK reader; their volumes add up to the
/// run's bridge liquid, and no line is longer than two radii and a rupture gap.
#[test]
fn the_bridges_are_written_as_lines_between_their_partners() {
    let text = BUILTIN
        .replace("scale = 0.1", "scale = 0.05")
        .replace("duration = 1.2", "duration = 0.35");
    let scene = Scene::parse(&text, "bridges").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = run_into(&scene, dir.path(), 2);
    let (mut seen, mut compared) = (0, 0);
    for dump in std::fs::read_dir(dir.path().join("vtk")).unwrap() {
        let path = dump.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Some(step) = name
            .strip_prefix("bridges_")
            .and_then(|s| s.strip_suffix(".vtk"))
        else {
            continue;
        };
        let step: u64 = step.parse().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let snap = wetdem::post::legacy::read(&path, text.as_bytes(), step).unwrap();
        // The runs' liquid samples fall on some of the snapshots' steps (and on the last).
        let time = step as f64 * outcome.dt;
        let sample = outcome
            .liquid
            .iter()
            .find(|l| (l.time - time).abs() < 0.5 * outcome.dt);
        let Some(volumes) = snap.cells.column("volume") else {
            assert!(
                sample.is_none_or(|l| l.bridges == 0.0),
                "{name}: no bridges written"
            );
            continue;
        };
        seen += volumes.len();
        if let Some(l) = sample {
            compared += 1;
            assert!(
                (volumes.iter().sum::<f64>() - l.bridges).abs() <= 1e-12 * l.bridges,
                "{name}"
            );
        }
        let shares = snap.cells.column("first_share").unwrap();
        assert!(shares
            .iter()
            .zip(volumes)
            .all(|(s, v)| *v > 0.0 && (0.0..=*v).contains(s)));
        let walls_of = snap.cells.column("wall").unwrap();
        let points: Vec<[f64; 3]> = text
            .lines()
            .skip_while(|l| !l.starts_with("POINTS"))
            .skip(1)
            .take(2 * volumes.len())
            .map(|l| {
                let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect();
        for (k, pair) in points.chunks(2).enumerate() {
            let length = (0..3)
                .map(|c| (pair[0][c] - pair[1][c]).powi(2))
                .sum::<f64>()
                .sqrt();
            // Two 5-10 mm spheres, or a sphere and its wall, less than 1 mm apart.
            let longest = if walls_of[k] < 0.0 { 0.011 } else { 0.0061 };
            assert!(
                length > 1e-4 && length < longest,
                "{name}, bridge {k}: {length} m"
            );
        }
    }
    assert!(
        seen > 10 && compared >= 1,
        "{seen} bridges in all snapshots, {compared} compared"
    );
}

#[test]
fn compare_from_release_counts_each_run_from_its_own_release() {
    use std::process::Command;
    let scene = small_scene(0.0, true);
    let release = scene.file.run.release;
    let (a, b, c) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    run_into(&scene, a.path(), 1);
    let retained = std::fs::read_to_string(a.path().join("fraction_retained.csv")).unwrap();
    let end: f64 = retained
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // B: A's curves, from a scene that says its bed was released `later` s after A's.
    let later = 0.013;
    for f in ["fraction_retained.csv", "summary.json"] {
        std::fs::copy(a.path().join(f), b.path().join(f)).unwrap();
    }
    let text = std::fs::read_to_string(a.path().join("scene.toml")).unwrap();
    let moved = text.replace(
        &format!("release = {release}"),
        &format!("release = {}", release + later),
    );
    assert_ne!(moved, text);
    std::fs::write(b.path().join("scene.toml"), moved).unwrap();
    let compare = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_wetdem"))
            .arg("compare")
            .args([a.path(), b.path()])
            .arg("--out")
            .arg(c.path())
            .args(extra)
            .output()
            .unwrap()
    };
    let span = || {
        let csv = std::fs::read_to_string(c.path().join("compare.csv")).unwrap();
        let times: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        (times[0], *times.last().unwrap())
    };
    assert!(compare(&[]).status.success());
    let (first, last) = span();
    assert!(
        first.abs() < 1e-12 && (last - end).abs() < 1e-9,
        "{first} {last}"
    );
    let o = compare(&["--from-release"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // From their releases, A starts at -release and B ends `later` before A does.
    let (first, last) = span();
    assert!((first + release).abs() < 1e-12, "{first}");
    assert!((last - (end - release - later)).abs() < 1e-12, "{last}");
    std::fs::remove_file(b.path().join("scene.toml")).unwrap();
    let o = compare(&["--from-release"]);
    assert!(!o.status.success());
    let message = String::from_utf8_lossy(&o.stderr);
    assert!(
        message.contains("scene.toml") && message.contains("--from-release"),
        "{message}"
    );
}
