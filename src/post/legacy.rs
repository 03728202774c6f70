//! Legacy VTK (`.vtk`) particle and mesh dumps.
//!
//! Debian's LIGGGHTS 3.8 links VTK 9 and writes legacy files of version 5.1 (cells as
//! `OFFSETS`/`CONNECTIVITY` arrays of `vtktypeint64`, point and cell data as `FIELD` arrays),
//! which vtkio 0.6 cannot parse; version 5.x ASCII is read here. Older files (4.x and below, as
//! written by VTK 8 and earlier LIGGGHTS builds) go through vtkio.

use super::error::{Location, ReadError};
use super::snapshot::{component_names, Snapshot, Table};
use super::vtk_model;
use std::path::Path;

/// Reads one legacy VTK file holding one snapshot at `step`.
pub fn read(path: &Path, bytes: &[u8], step: u64) -> Result<Snapshot, ReadError> {
    let first_line = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
    let first = String::from_utf8_lossy(first_line);
    let version = first
        .trim()
        .strip_prefix("# vtk DataFile Version ")
        .ok_or_else(|| {
            ReadError::new(
                path,
                Location::Line(1),
                "not a legacy VTK file (no `# vtk DataFile Version` line)",
            )
        })?;
    let major: u32 = version
        .split('.')
        .next()
        .and_then(|m| m.trim().parse().ok())
        .ok_or_else(|| {
            ReadError::new(
                path,
                Location::Line(1),
                format!("unreadable version `{}`", version.trim()),
            )
        })?;
    if major >= 5 {
        Tokens::new(path, bytes)?.snapshot(step)
    } else {
        let vtk = vtk_model::guarded(path, || vtkio::Vtk::parse_legacy_be(bytes))?;
        vtk_model::snapshot(path, vtk, step)
    }
}

/// A version 5 file as whitespace-separated tokens with their line numbers, read section by
/// section.
struct Tokens<'a> {
    path: &'a Path,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'a>>>,
    current: std::str::SplitAsciiWhitespace<'a>,
    line_no: u64,
}

impl<'a> Tokens<'a> {
    fn error(&self, message: impl Into<String>) -> ReadError {
        ReadError::new(self.path, Location::Line(self.line_no), message)
    }

    fn next(&mut self) -> Option<&'a str> {
        loop {
            if let Some(t) = self.current.next() {
                return Some(t);
            }
            let (i, line) = self.lines.next()?;
            self.line_no = i as u64 + 1;
            self.current = line.split_ascii_whitespace();
        }
    }

    /// The rest of the current line as one string (titles, array headers).
    fn rest_of_line(&mut self) -> Vec<&'a str> {
        std::mem::replace(&mut self.current, "".split_ascii_whitespace()).collect()
    }

    fn keyword(&mut self, expected: &str) -> Result<(), ReadError> {
        match self.next() {
            Some(t) if t.eq_ignore_ascii_case(expected) => Ok(()),
            Some(t) => Err(self.error(format!("expected `{expected}`, found `{t}`"))),
            None => Err(self.error(format!(
                "file ends where `{expected}` was expected (truncated?)"
            ))),
        }
    }

    fn count(&mut self, what: &str) -> Result<usize, ReadError> {
        match self.next() {
            Some(t) => t
                .parse()
                .map_err(|_| self.error(format!("`{t}` is not a count")).with_field(what)),
            None => Err(self
                .error("file ends where a count was expected (truncated?)")
                .with_field(what)),
        }
    }

    fn numbers(&mut self, n: usize, field: &str) -> Result<Vec<f64>, ReadError> {
        let mut out = Vec::with_capacity(n.min(1 << 20));
        for k in 0..n {
            match self.next() {
                Some(t) => match t.parse::<f64>() {
                    Ok(v) => out.push(v),
                    Err(_) => {
                        return Err(self
                            .error(format!("`{t}` is not a number (value {} of {n})", k + 1))
                            .with_field(field))
                    }
                },
                None => {
                    return Err(self
                        .error(format!(
                            "file ends after {k} of {n} values (truncated, or a count is wrong)"
                        ))
                        .with_field(field))
                }
            }
        }
        Ok(out)
    }
}

impl<'a> Tokens<'a> {
    fn new(path: &'a Path, bytes: &'a [u8]) -> Result<Self, ReadError> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let line = bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count() as u64
                + 1;
            ReadError::new(
                path,
                Location::Line(line),
                "not ASCII text (binary legacy VTK 5.x is not supported; LIGGGHTS writes ASCII)",
            )
        })?;
        let mut lines = text.lines().enumerate().peekable();
        // Header: version line, title line, then the format.
        lines.next();
        lines.next();
        Ok(Tokens {
            path,
            lines,
            current: "".split_ascii_whitespace(),
            line_no: 2,
        })
    }

    fn snapshot(mut self, step: u64) -> Result<Snapshot, ReadError> {
        self.header()?;
        let mut sections = Sections::default();
        while let Some(word) = self.next() {
            match word.to_ascii_uppercase().as_str() {
                "POINTS" => {
                    let n = self.count("POINTS")?;
                    self.next(); // the data type: float or double
                    sections.points = Some(self.numbers(3 * n, "POINTS")?);
                }
                section @ ("VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS") => {
                    let n = self.cells(section)?;
                    sections.cells += n;
                    if section != "VERTICES" {
                        sections.faces += n;
                    }
                }
                "CELL_TYPES" => {
                    let n = self.count("CELL_TYPES")?;
                    self.numbers(n, "CELL_TYPES")?;
                }
                "POINT_DATA" => {
                    let n = self.count("POINT_DATA")?;
                    sections.point_data = Some(Table::new(n));
                    sections.filling = Filling::PointData;
                }
                "CELL_DATA" => {
                    let n = self.count("CELL_DATA")?;
                    sections.cell_data = Some(Table::new(n));
                    sections.filling = Filling::CellData;
                }
                "METADATA" => {
                    // VTK 9 writes information keys here; they carry no data.
                    while self.lines.peek().is_some_and(|(_, l)| !l.trim().is_empty()) {
                        self.lines.next();
                    }
                    self.rest_of_line();
                }
                attribute @ ("FIELD" | "SCALARS" | "VECTORS" | "NORMALS") => {
                    let Some(table) = sections.data() else {
                        return Err(
                            self.error(format!("`{attribute}` before POINT_DATA or CELL_DATA"))
                        );
                    };
                    if attribute == "FIELD" {
                        self.field_arrays(table)?;
                    } else {
                        self.attribute(attribute, table)?;
                    }
                }
                other => return Err(self.error(format!("unexpected `{other}`"))),
            }
        }
        sections.into_snapshot(&self, step)
    }

    /// The format line and the dataset: ASCII, and particles or a mesh.
    fn header(&mut self) -> Result<(), ReadError> {
        match self.next() {
            Some(f) if f.eq_ignore_ascii_case("ASCII") => {}
            Some(f) if f.eq_ignore_ascii_case("BINARY") => {
                return Err(
                    self.error("binary legacy VTK 5.x is not supported (LIGGGHTS writes ASCII)")
                );
            }
            Some(f) => return Err(self.error(format!("expected ASCII or BINARY, found `{f}`"))),
            None => return Err(self.error("file ends after the header (truncated?)")),
        }
        self.keyword("DATASET")?;
        let kind = self.next().unwrap_or_default().to_ascii_uppercase();
        if kind != "POLYDATA" && kind != "UNSTRUCTURED_GRID" {
            return Err(self
                .error(format!(
                    "dataset `{kind}` holds neither particles nor a mesh (a bounding-box file?)"
                ))
                .with_field("DATASET"));
        }
        Ok(())
    }

    /// One cell section of version 5 (`OFFSETS` and `CONNECTIVITY` arrays), checked and
    /// skipped: its number of cells.
    fn cells(&mut self, section: &str) -> Result<usize, ReadError> {
        let offsets = self.count(section)?;
        let size = self.count(section)?;
        let n = offsets.checked_sub(1).ok_or_else(|| {
            self.error("offset count must be at least 1")
                .with_field(section)
        })?;
        self.keyword("OFFSETS")?;
        self.next();
        let off = self.numbers(offsets, &format!("{section} OFFSETS"))?;
        if off.last().copied() != Some(size as f64) {
            return Err(self
                .error(format!(
                    "last offset {:?} differs from the connectivity size {size}",
                    off.last()
                ))
                .with_field(section));
        }
        self.keyword("CONNECTIVITY")?;
        self.next();
        self.numbers(size, &format!("{section} CONNECTIVITY"))?;
        Ok(n)
    }

    /// A `FIELD` section's arrays into `table`, each with as many tuples as it has rows.
    fn field_arrays(&mut self, table: &mut Table) -> Result<(), ReadError> {
        let rows = table.rows();
        self.next();
        let arrays = self.count("FIELD")?;
        for _ in 0..arrays {
            let name = self
                .next()
                .ok_or_else(|| {
                    self.error("file ends where a FIELD array was expected (truncated?)")
                })?
                .to_string();
            let comps = self.count(&name)?;
            let tuples = self.count(&name)?;
            self.next();
            if comps == 0 {
                return Err(self.error("array has 0 components").with_field(name));
            }
            if tuples != rows {
                return Err(self
                    .error(format!(
                        "array has {tuples} tuples, the data section says {rows}"
                    ))
                    .with_field(name));
            }
            let values = self.numbers(comps * tuples, &name)?;
            push_components(table, &name, comps, values);
        }
        Ok(())
    }

    /// A `SCALARS`, `VECTORS` or `NORMALS` attribute into `table`.
    fn attribute(&mut self, attribute: &str, table: &mut Table) -> Result<(), ReadError> {
        let header = self.rest_of_line();
        let name = header.first().copied().unwrap_or("unnamed").to_string();
        let comps = match attribute {
            "SCALARS" => header.get(2).and_then(|c| c.parse().ok()).unwrap_or(1),
            _ => 3,
        };
        if attribute == "SCALARS" {
            self.keyword("LOOKUP_TABLE")?;
            self.rest_of_line();
        }
        let values = self.numbers(comps * table.rows(), &name)?;
        push_components(table, &name, comps, values);
        Ok(())
    }
}

/// What the sections of one file have given so far.
#[derive(Default)]
struct Sections {
    points: Option<Vec<f64>>,
    /// Cells of every kind, and those of them that are faces (not vertices): a file with faces
    /// is a mesh, one without is particles.
    cells: usize,
    faces: usize,
    point_data: Option<Table>,
    cell_data: Option<Table>,
    /// The data section the attributes that follow fill.
    filling: Filling,
}

#[derive(Default)]
enum Filling {
    #[default]
    Nothing,
    PointData,
    CellData,
}

impl Sections {
    /// The data section being filled.
    fn data(&mut self) -> Option<&mut Table> {
        match self.filling {
            Filling::CellData => self.cell_data.as_mut(),
            Filling::PointData => self.point_data.as_mut(),
            Filling::Nothing => None,
        }
    }

    /// A mesh's cells with their data, or the particles (the points) with theirs; `t` places
    /// an error at the end of the file.
    fn into_snapshot(self, t: &Tokens, step: u64) -> Result<Snapshot, ReadError> {
        let points = self
            .points
            .ok_or_else(|| t.error("no POINTS section").with_field("POINTS"))?;
        let n_points = points.len() / 3;
        let mut snapshot = Snapshot {
            step,
            particles: Table::new(0),
            cells: Table::new(0),
        };
        if self.faces > 0 {
            let cells = self.cells;
            let table = self.cell_data.unwrap_or_else(|| Table::new(cells));
            if table.rows() != cells {
                return Err(t
                    .error(format!(
                        "CELL_DATA has {} rows for {cells} cells",
                        table.rows()
                    ))
                    .with_field("CELL_DATA"));
            }
            snapshot.cells = table;
        } else {
            let mut table = Table::new(n_points);
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                table.push(*axis, points.iter().skip(k).step_by(3).copied().collect());
            }
            if let Some(data) = self.point_data {
                if data.rows() != n_points {
                    return Err(t
                        .error(format!(
                            "POINT_DATA has {} rows for {n_points} points",
                            data.rows()
                        ))
                        .with_field("POINT_DATA"));
                }
                table.append_columns(data);
            }
            snapshot.particles = table;
        }
        Ok(snapshot)
    }
}

fn push_components(table: &mut Table, name: &str, comps: usize, values: Vec<f64>) {
    let names = component_names(name, comps);
    for (k, column) in names.into_iter().enumerate() {
        table.push(
            column,
            values
                .iter()
                .skip(k)
                .step_by(comps.max(1))
                .copied()
                .collect(),
        );
    }
}
