//! LIGGGHTS/LAMMPS `dump custom` text, read one snapshot at a time (a file may hold one
//! snapshot or thousands). Columns may come in any order; `f_ID[i]`, `c_ID`, `v_NAME` columns are
//! kept under their header names. Gzipped files (`.gz`, recognised by their magic bytes) are
//! decompressed on the fly.

use super::error::{Location, ReadError};
use super::snapshot::{Snapshot, Table};
use flate2::read::MultiGzDecoder;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Streaming reader of a `dump custom` file: an iterator over its snapshots.
pub struct TextDump<R> {
    input: R,
    path: PathBuf,
    line_no: u64,
    line: Vec<u8>,
    failed: bool,
    snapshots: usize,
}

/// Opens a dump file, gzipped or not.
pub fn open(path: &Path) -> Result<TextDump<Box<dyn BufRead + Send>>, ReadError> {
    let file = File::open(path)
        .map_err(|e| ReadError::new(path, Location::File, format!("cannot open: {e}")))?;
    let mut buffered = BufReader::with_capacity(1 << 16, file);
    let magic = buffered
        .fill_buf()
        .map_err(|e| ReadError::new(path, Location::File, format!("cannot read: {e}")))?;
    let input: Box<dyn BufRead + Send> = if magic.starts_with(&[0x1f, 0x8b]) {
        Box::new(BufReader::with_capacity(
            1 << 16,
            MultiGzDecoder::new(buffered),
        ))
    } else {
        Box::new(buffered)
    };
    Ok(TextDump::new(input, path))
}

impl<R: BufRead> TextDump<R> {
    /// Reads from `input`; `path` names it in errors.
    pub fn new(input: R, path: &Path) -> Self {
        Self {
            input,
            path: path.to_path_buf(),
            line_no: 0,
            line: Vec::new(),
            failed: false,
            snapshots: 0,
        }
    }

    fn error(&self, message: impl Into<String>) -> ReadError {
        ReadError::new(&self.path, Location::Line(self.line_no), message)
    }

    /// The next line without its end-of-line; `None` at the end of the input.
    fn next_line(&mut self) -> Result<Option<&str>, ReadError> {
        self.line.clear();
        let n = self.input.read_until(b'\n', &mut self.line).map_err(|e| {
            ReadError::new(
                &self.path,
                Location::Line(self.line_no + 1),
                format!("cannot read (damaged or truncated file?): {e}"),
            )
        })?;
        if n == 0 {
            return Ok(None);
        }
        self.line_no += 1;
        while matches!(self.line.last(), Some(b'\n' | b'\r')) {
            self.line.pop();
        }
        match std::str::from_utf8(&self.line) {
            Ok(s) => Ok(Some(s)),
            Err(e) => Err(self.error(format!(
                "not text (invalid UTF-8 at column {})",
                e.valid_up_to() + 1
            ))),
        }
    }

    fn require_line(&mut self, what: &str) -> Result<String, ReadError> {
        match self.next_line()? {
            Some(l) => Ok(l.to_string()),
            None => Err(self.error(format!("file ends where {what} was expected (truncated?)"))),
        }
    }

    fn require_item(&mut self, item: &str) -> Result<String, ReadError> {
        let line = self.require_line(&format!("`ITEM: {item}`"))?;
        match line
            .strip_prefix("ITEM: ")
            .filter(|rest| rest.starts_with(item))
        {
            Some(rest) => Ok(rest[item.len()..].trim().to_string()),
            None => Err(self
                .error(format!(
                    "expected `ITEM: {item}`, found `{}`",
                    shorten(&line)
                ))
                .with_field(item)),
        }
    }

    fn parse_count(&mut self, item: &str) -> Result<u64, ReadError> {
        let line = self.require_line(item)?;
        line.trim().parse::<u64>().map_err(|_| {
            self.error(format!(
                "`{}` is not a non-negative integer",
                shorten(line.trim())
            ))
            .with_field(item)
        })
    }

    fn read_snapshot(&mut self, first_line: String) -> Result<Snapshot, ReadError> {
        let step = self.read_timestep(first_line)?;
        self.require_item("NUMBER OF ATOMS")?;
        let atoms = self.parse_count("NUMBER OF ATOMS")?;
        let atoms = usize::try_from(atoms).map_err(|_| {
            self.error("atom count too large")
                .with_field("NUMBER OF ATOMS")
        })?;
        self.read_box_bounds()?;
        let names = self.read_columns()?;
        let values = self.read_rows(atoms, &names)?;
        let width = names.len();
        let mut particles = Table::new(atoms);
        for (k, name) in names.into_iter().enumerate() {
            particles.push(
                name,
                values.iter().skip(k).step_by(width).copied().collect(),
            );
        }
        Ok(Snapshot {
            step,
            particles,
            cells: Table::new(0),
        })
    }

    /// The snapshot's `ITEM: TIMESTEP` (after the optional items newer LAMMPS writes before it)
    /// and its value.
    fn read_timestep(&mut self, first_line: String) -> Result<u64, ReadError> {
        let mut header = first_line;
        // Newer LAMMPS writes optional UNITS and TIME items before TIMESTEP.
        let optional = |h: &str| {
            h.starts_with("ITEM: UNITS")
                || (h.starts_with("ITEM: TIME") && !h.starts_with("ITEM: TIMESTEP"))
        };
        while optional(&header) {
            self.require_line("the value of the item")?;
            header = self.require_line("`ITEM: TIMESTEP`")?;
        }
        if header.trim_end() != "ITEM: TIMESTEP" {
            return Err(self
                .error(format!(
                    "expected `ITEM: TIMESTEP`, found `{}` (not a dump custom file?)",
                    shorten(&header)
                ))
                .with_field("TIMESTEP"));
        }
        self.parse_count("TIMESTEP")
    }

    /// `ITEM: BOX BOUNDS` and its three lines of 2 or 3 numbers (3 for a triclinic box), read to
    /// be checked: the analyses do not use the box.
    fn read_box_bounds(&mut self) -> Result<(), ReadError> {
        self.require_item("BOX BOUNDS")?;
        for axis in ["x", "y", "z"] {
            let line = self.require_line("a box bounds line")?;
            let n = line
                .split_ascii_whitespace()
                .filter(|t| t.parse::<f64>().is_ok())
                .count();
            let tokens = line.split_ascii_whitespace().count();
            if !(2..=3).contains(&tokens) || n != tokens {
                return Err(self
                    .error(format!(
                        "box bounds for {axis} must be 2 or 3 numbers, found `{}`",
                        shorten(&line)
                    ))
                    .with_field("BOX BOUNDS"));
            }
        }
        Ok(())
    }

    /// The column names of `ITEM: ATOMS`, at least one, none twice.
    fn read_columns(&mut self) -> Result<Vec<String>, ReadError> {
        let names: Vec<String> = self
            .require_item("ATOMS")?
            .split_ascii_whitespace()
            .map(str::to_string)
            .collect();
        if names.is_empty() {
            return Err(self
                .error("`ITEM: ATOMS` lists no columns")
                .with_field("ATOMS"));
        }
        if let Some(dup) = names
            .iter()
            .enumerate()
            .find(|(i, n)| names[..*i].contains(n))
            .map(|(_, n)| n.clone())
        {
            return Err(self.error("column appears twice").with_field(dup));
        }
        Ok(names)
    }

    /// The `atoms` rows of the columns `names`, row-major (one contiguous push per value; the
    /// caller makes the columns). The capacity is capped against absurd counts in damaged
    /// headers.
    fn read_rows(&mut self, atoms: usize, names: &[String]) -> Result<Vec<f64>, ReadError> {
        let width = names.len();
        let mut values: Vec<f64> = Vec::with_capacity(atoms.min(1 << 16) * width);
        for row in 0..atoms {
            let Some(line) = self.next_line()? else {
                let msg = format!(
                    "file ends after {row} of {atoms} atoms (truncated, or NUMBER OF ATOMS wrong)"
                );
                return Err(self.error(msg).with_field("ATOMS"));
            };
            if line.starts_with("ITEM:") {
                let msg = format!(
                    "found `{}` after {row} of {atoms} atoms (NUMBER OF ATOMS wrong)",
                    shorten(line)
                );
                return Err(self.error(msg).with_field("ATOMS"));
            }
            let mut tokens = line.split_ascii_whitespace();
            let start = values.len();
            let mut bad: Option<(usize, String)> = None;
            for (k, t) in tokens.by_ref().take(width).enumerate() {
                match t.parse::<f64>() {
                    Ok(v) => values.push(v),
                    Err(_) => {
                        bad = Some((k, t.to_string()));
                        break;
                    }
                }
            }
            if let Some((k, t)) = bad {
                return Err(self
                    .error(format!("`{}` is not a number", shorten(&t)))
                    .with_field(names[k].clone()));
            }
            let count = values.len() - start;
            let extra = tokens.count();
            if count < width || extra > 0 {
                let msg = format!(
                    "atom line has {} values, the header lists {width} columns",
                    count + extra
                );
                return Err(self.error(msg).with_field("ATOMS"));
            }
        }
        Ok(values)
    }
}

impl<R: BufRead> Iterator for TextDump<R> {
    type Item = Result<Snapshot, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let first = loop {
            let none_yet = self.snapshots == 0;
            match self.next_line() {
                Ok(None) if none_yet => {
                    self.failed = true;
                    return Some(Err(ReadError::new(
                        &self.path,
                        Location::File,
                        "empty file (no snapshot)",
                    )));
                }
                Ok(None) => return None,
                Ok(Some(l)) if l.trim().is_empty() => continue,
                Ok(Some(l)) => break l.to_string(),
                Err(e) => {
                    self.failed = true;
                    return Some(Err(e));
                }
            }
        };
        let result = self.read_snapshot(first);
        self.failed = result.is_err();
        self.snapshots += 1;
        Some(result)
    }
}

/// Reads every snapshot of a byte buffer (for tools and fuzzing; files go through [`open`]).
pub fn read_bytes(bytes: &[u8], name: &Path) -> Result<Vec<Snapshot>, ReadError> {
    let input: Box<dyn BufRead> = if bytes.starts_with(&[0x1f, 0x8b]) {
        Box::new(BufReader::new(MultiGzDecoder::new(bytes)))
    } else {
        Box::new(bytes)
    };
    TextDump::new(input, name).collect()
}

fn shorten(s: &str) -> String {
    const MAX: usize = 60;
    match s.char_indices().nth(MAX) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

/// Whether the first bytes look like a `dump custom` file (or a gzipped file).
pub fn sniff(head: &[u8]) -> bool {
    head.starts_with(&[0x1f, 0x8b]) || head.starts_with(b"ITEM:")
}
