//! Bad command lines, every subcommand: a corpus of invocations, each with what its error must
//! name (the flag, the value or the file). Each must fail without a panic and leave nothing in
//! the directory it ran in.

use std::path::Path;
use std::process::Command;

/// Invocations that must fail, and the fragment their error must hold. Files named here do not
/// exist unless the test made them (`bad.toml`, `empty/`).
const CORPUS: &[(&[&str], &str)] = &[
    // screen
    (&["screen", "--case", "0"], "--case"),
    (&["screen", "--case", "19"], "--case"),
    (&["screen", "--threads", "0"], "--threads"),
    (&["screen", "--threads", "x"], "--threads"),
    (&["screen", "--engine", "lammps"], "--engine"),
    (&["screen", "--np", "0", "--engine", "liggghts"], "--np"),
    (
        &["screen", "--checkpoint-every", "nan"],
        "--checkpoint-every",
    ),
    (&["screen", "absent.toml"], "absent.toml"),
    (&["screen", "bad.toml"], "bad.toml:1"),
    (&["screen", "--colour", "red"], "--colour"),
    // campaign
    (&["campaign", "--cases", "0"], "--cases"),
    (&["campaign", "--cases", "19"], "--cases"),
    (&["campaign", "--cases", "3-1"], "3-1"),
    (&["campaign", "--cases", "1,,2"], "--cases"),
    (&["campaign", "--seeds", "0"], "--seeds"),
    (&["campaign", "--jobs", "0"], "--jobs"),
    (&["campaign", "--duration", "nan"], "--duration"),
    (&["campaign", "--duration", "inf"], "--duration"),
    (&["campaign", "--scale", "0"], "--scale"),
    (&["campaign", "--scale", "2"], "particles.scale"),
    (&["campaign", "--dump-interval", "0"], "--dump-interval"),
    (&["campaign", "--engine", "lammps"], "--engine"),
    (&["campaign", "--threads", "0"], "--threads"),
    // liggghts
    (&["liggghts", "absent.in"], "absent.in"),
    // post
    (&["post", "empty"], "--bin-below"),
    (
        &["post", "empty", "--bin-below", "0", "--bin-axis", "w"],
        "--bin-axis",
    ),
    (&["post", "empty", "--bin-below", "x"], "--bin-below"),
    (
        &["post", "empty", "--bin-below", "0", "--classes", "colour"],
        "--classes",
    ),
    (&["post", "absent", "--bin-below", "0"], "absent"),
    // compare
    (&["compare", "absent", "--against", "empty"], "absent"),
    (&["compare", "empty", "--against", "empty"], "empty"),
    // bridge
    (
        &[
            "bridge", "rupture", "--r1", "1e-3", "--r2", "wall", "--volume", "-1", "--theta1",
            "30", "--theta2", "30",
        ],
        "--volume",
    ),
    (
        &[
            "bridge", "rupture", "--r1", "nan", "--r2", "wall", "--volume", "1e-10", "--theta1",
            "30", "--theta2", "30",
        ],
        "--r1",
    ),
    (
        &[
            "bridge", "transfer", "--theta1", "90", "--theta2", "30", "--out", "t.csv",
        ],
        "--theta1",
    ),
    (
        &[
            "bridge", "transfer", "--theta1", "30", "--theta2", "30", "--points", "0", "--out",
            "t.csv",
        ],
        "--points",
    ),
    // bench and validate
    (&["bench", "--steps", "0"], "--steps"),
    (&["bench", "--warmup", "nan"], "--warmup"),
    (
        &["validate", "--out", "/proc/wetdem-cannot-be-here"],
        "/proc/wetdem-cannot-be-here",
    ),
    (&["no-such-command"], "no-such-command"),
];

/// The directory's entries, recursively, as paths relative to it.
fn entries(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        out.push(path.strip_prefix(dir).unwrap().display().to_string());
        if path.is_dir() {
            for inner in entries(&path) {
                out.push(format!(
                    "{}/{inner}",
                    path.file_name().unwrap().to_string_lossy()
                ));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn every_bad_command_line_is_an_error_naming_what_is_wrong_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), "x = \n").unwrap();
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    let before = entries(dir.path());
    for (args, named) in CORPUS {
        let out = Command::new(env!("CARGO_BIN_EXE_wetdem"))
            .args(*args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert!(
            stderr.starts_with("wetdem: error: ") || stderr.starts_with("error: "),
            "{args:?}: {stderr}"
        );
        assert!(
            stderr.contains(named),
            "{args:?} does not name {named}: {stderr}"
        );
        assert_eq!(entries(dir.path()), before, "{args:?} left files behind");
    }
}
