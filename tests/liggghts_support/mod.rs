//! Running the real `wetdem liggghts` (Debian's LIGGGHTS, real MPI) from the integration tests,
//! and reading the `dump custom` text files it writes.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn inputs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("liggghts_inputs")
}

/// Runs `wetdem liggghts SCRIPT [--np N] -var inputs DIR -var ...` in `dir`.
pub fn run(dir: &Path, script: &str, ranks: usize, vars: &[(&str, String)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_wetdem"));
    cmd.current_dir(dir)
        .arg("liggghts")
        .arg(inputs().join(script));
    if ranks > 1 {
        cmd.arg("--np").arg(ranks.to_string());
    }
    cmd.arg("-var").arg("inputs").arg(inputs());
    for (name, value) in vars {
        cmd.arg("-var").arg(name).arg(value);
    }
    cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    cmd.output().expect("wetdem binary runs")
}

pub fn run_ok(dir: &Path, script: &str, ranks: usize, vars: &[(&str, String)]) -> String {
    let out = run(dir, script, ranks, vars);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "wetdem liggghts {script} failed ({}):\n{}\n{}",
        out.status,
        stdout
            .lines()
            .rev()
            .take(30)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n"),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// One snapshot of a dump: column name -> values, rows sorted by atom id.
pub struct Frame {
    pub step: u64,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Frame {
    pub fn col(&self, name: &str) -> usize {
        self.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("dump has no column {name}: {:?}", self.columns))
    }

    pub fn value(&self, id: u64, name: &str) -> f64 {
        let c = self.col(name);
        let idc = self.col("id");
        self.rows
            .iter()
            .find(|r| r[idc] as u64 == id)
            .unwrap_or_else(|| panic!("no atom {id} at step {}", self.step))[c]
    }
}

/// Reads a `dump custom` text file (several files of one parallel dump are not used here).
pub fn read_dump(path: &Path) -> Vec<Frame> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut frames = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        assert_eq!(
            line,
            "ITEM: TIMESTEP",
            "{}: unexpected line {line}",
            path.display()
        );
        let step: u64 = lines.next().unwrap().trim().parse().unwrap();
        assert_eq!(lines.next().unwrap(), "ITEM: NUMBER OF ATOMS");
        let n: usize = lines.next().unwrap().trim().parse().unwrap();
        let bounds = lines.next().unwrap();
        assert!(bounds.starts_with("ITEM: BOX BOUNDS"));
        for _ in 0..3 {
            lines.next();
        }
        let header = lines.next().unwrap();
        let columns: Vec<String> = header
            .trim_start_matches("ITEM: ATOMS")
            .split_whitespace()
            .map(String::from)
            .collect();
        let mut rows: Vec<Vec<f64>> = (0..n)
            .map(|_| {
                lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|w| w.parse().unwrap())
                    .collect()
            })
            .collect();
        let idc = columns
            .iter()
            .position(|c| c == "id")
            .expect("dump has ids");
        rows.sort_by(|a, b| a[idc].partial_cmp(&b[idc]).unwrap());
        frames.push(Frame {
            step,
            columns,
            rows,
        });
    }
    frames
}

/// The frames of every dump file in `dir` (one snapshot per file, as a case writes its
/// samples), in step order.
pub fn read_dumps(dir: &Path) -> Vec<Frame> {
    let mut frames: Vec<Frame> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flat_map(|entry| read_dump(&entry.unwrap().path()))
        .collect();
    frames.sort_by_key(|f| f.step);
    frames
}

/// Frames keyed by step (a run's setup frame repeats the previous run's last step: keep the last).
pub fn by_step(frames: Vec<Frame>) -> BTreeMap<u64, Frame> {
    frames.into_iter().map(|f| (f.step, f)).collect()
}

/// The values of a `thermo_style custom` table in LIGGGHTS's screen output, all runs together.
pub fn thermo(stdout: &str, first_column: &str) -> Vec<Vec<f64>> {
    let mut rows = Vec::new();
    let mut inside = false;
    for line in stdout.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.first() == Some(&first_column) {
            inside = true;
            continue;
        }
        if line.starts_with("Loop time") {
            inside = false;
        }
        // Other output (insertion progress, warnings) may come between the rows.
        if inside {
            if let Ok(v) = words
                .iter()
                .map(|w| w.parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
            {
                if !v.is_empty() {
                    rows.push(v);
                }
            }
        }
    }
    rows
}

/// The liquid ledger of every thermo row of `step atoms ke f_wet[1] .. f_wet[7]` balances:
/// the liquid in the system (`f_wet[6]`) equals the liquid put in (`f_wet[7]`) to 1e-10.
pub fn assert_ledger_balanced(rows: &[Vec<f64>], what: &str) {
    for row in rows {
        assert!(
            (row[8] - row[9]).abs() <= 1e-10 * row[9],
            "{what}: ledger {row:?}"
        );
    }
}
