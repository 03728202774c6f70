//! A run's CSV outputs as both engines write them (`fraction_retained.csv`, `counts.csv`,
//! `liquid.csv`, ...): numbers under one header line.

#![allow(dead_code)]

use std::path::Path;

/// The header and the rows of the CSV file `name` in the run directory `run`.
pub fn table(run: &Path, name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(run.join(name)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// How many of the run's samples come before the first sphere reached the collecting bin
/// (every `passed` column of `counts.csv` still zero).
pub fn samples_before_any_pass(run: &Path) -> usize {
    let (header, counts) = table(run, "counts.csv");
    let passed: Vec<usize> = (0..header.len())
        .filter(|&k| header[k].starts_with("passed"))
        .collect();
    counts
        .iter()
        .take_while(|count| passed.iter().all(|&k| count[k] == 0.0))
        .count()
}
