//! Which files make a run, what format each is, and reading them in parallel.
//!
//! Timesteps: a `dump custom` text file states each snapshot's step (`ITEM: TIMESTEP`). VTK
//! files do not: LIGGGHTS writes one file per snapshot with the step in its name
//! (`dump*.vtk` -> `dump12000.vtk`), so the step of a VTK file is the last run of digits in its
//! name, and a VTK file whose name has no digits is refused. Parallel pieces (`dump12000_1.vtp`)
//! are read through their `.pvtp`, which gives the step; pieces listed by a `.pvtp` among the
//! inputs are skipped as inputs of their own. Files named `*boundingBox*` (LIGGGHTS writes them
//! beside every VTK dump) are skipped.

use super::error::{Location, ReadError};
use super::snapshot::Snapshot;
use super::{legacy, text, xml};
use rayon::prelude::*;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `dump custom` text, plain or gzipped.
    Text,
    /// Legacy VTK, `.vtk`.
    Legacy,
    /// XML VTK, `.vtp`, `.vtu`, `.pvtp`, `.pvtu`.
    Xml,
}

#[derive(Clone, Debug, PartialEq)]
pub struct DumpFile {
    pub path: PathBuf,
    pub format: Format,
}

impl DumpFile {
    pub fn new(path: PathBuf) -> Self {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let format = if name.ends_with(".vtk") {
            Format::Legacy
        } else if [".vtp", ".vtu", ".pvtp", ".pvtu"]
            .iter()
            .any(|e| name.ends_with(e))
        {
            Format::Xml
        } else {
            Format::Text
        };
        Self { path, format }
    }

    /// The file's name up to its first dot: where the series and the step are read.
    fn stem(&self) -> String {
        let name = self
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        name.split('.').next().unwrap_or(&name).to_string()
    }

    /// The series a file belongs to: its name without the step digits and the extension
    /// (`mesh_floor12000.vtk` -> `mesh_floor`); names the walls of mesh dumps.
    pub fn series(&self) -> String {
        let stem = self.stem();
        let (head, _) = split_last_digits(&stem);
        let trimmed = head.trim_end_matches(['_', '-', '.']);
        if trimmed.is_empty() {
            stem
        } else {
            trimmed.to_string()
        }
    }

    /// The step encoded in a VTK file's name.
    pub fn step_from_name(&self) -> Result<u64, ReadError> {
        let stem = self.stem();
        let (_, digits) = split_last_digits(&stem);
        digits.parse().map_err(|_| {
            ReadError::new(&self.path, Location::File, "a VTK dump needs its timestep in the file name (as LIGGGHTS writes dump*.vtk), and this name has no digits")
        })
    }

    /// Streams the file's snapshots into `each`.
    pub fn read(
        &self,
        mut each: impl FnMut(Snapshot) -> Result<(), ReadError>,
    ) -> Result<(), ReadError> {
        match self.format {
            Format::Text => {
                for snapshot in text::open(&self.path)? {
                    each(snapshot?)?;
                }
                Ok(())
            }
            Format::Legacy | Format::Xml => {
                let step = self.step_from_name()?;
                let bytes = std::fs::read(&self.path).map_err(|e| {
                    ReadError::new(&self.path, Location::File, format!("cannot read: {e}"))
                })?;
                if bytes.is_empty() {
                    return Err(ReadError::new(&self.path, Location::File, "empty file"));
                }
                let snapshot = if self.format == Format::Legacy {
                    legacy::read(&self.path, &bytes, step)?
                } else {
                    xml::read(&self.path, &bytes, step)?
                };
                each(snapshot)
            }
        }
    }
}

/// (everything before the last run of digits, that run). The run may be empty.
fn split_last_digits(s: &str) -> (&str, &str) {
    let end = s.rfind(|c: char| c.is_ascii_digit()).map_or(0, |i| i + 1);
    let start = s[..end]
        .rfind(|c: char| !c.is_ascii_digit())
        .map_or(0, |i| i + 1);
    (&s[..start], &s[start..end])
}

/// The dump files named by `inputs` (files, or directories whose files are taken), in a stable
/// order, without bounding-box files and without pieces that a listed `.pvtp` reads.
pub fn collect(inputs: &[PathBuf]) -> Result<Vec<DumpFile>, ReadError> {
    let mut paths = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let entries = std::fs::read_dir(input).map_err(|e| {
                ReadError::new(input, Location::File, format!("cannot list directory: {e}"))
            })?;
            let mut inside: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file()
                        && !p
                            .file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
                })
                .collect();
            inside.sort();
            paths.extend(inside);
        } else if input.exists() {
            paths.push(input.clone());
        } else {
            return Err(ReadError::new(
                input,
                Location::File,
                "no such file or directory",
            ));
        }
    }
    paths.retain(|p| {
        !p.file_name()
            .is_some_and(|n| n.to_string_lossy().contains("boundingBox"))
    });
    let pieces: HashSet<PathBuf> = paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "pvtp" || e == "pvtu"))
        .flat_map(|p| parallel_sources(p))
        .collect();
    let mut files: Vec<DumpFile> = paths
        .into_iter()
        .filter(|p| !pieces.contains(p))
        .map(DumpFile::new)
        .collect();
    files.dedup_by(|a, b| a.path == b.path);
    Ok(files)
}

/// The piece files a parallel VTK file lists (a cheap scan; the full read checks them).
fn parallel_sources(path: &Path) -> Vec<PathBuf> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let dir = path.parent().unwrap_or(Path::new(""));
    text.split("Source=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .map(|s| dir.join(s))
        .collect()
}

/// Reads every file (in parallel over files on `threads` threads, or rayon's default when
/// `None`), reducing each snapshot with `reduce` as soon as it is parsed. Results come back in
/// file order, then snapshot order; the first failing file (in that order) gives the error.
pub fn map_snapshots<T, F>(
    files: &[DumpFile],
    threads: Option<usize>,
    reduce: F,
) -> Result<Vec<T>, ReadError>
where
    T: Send,
    F: Fn(&DumpFile, Snapshot) -> Result<T, ReadError> + Sync,
{
    map_snapshots_with_progress(files, threads, reduce, &|| {})
}

/// [`map_snapshots`], calling `file_done` after each file.
pub fn map_snapshots_with_progress<T, F>(
    files: &[DumpFile],
    threads: Option<usize>,
    reduce: F,
    file_done: &(dyn Fn() + Sync),
) -> Result<Vec<T>, ReadError>
where
    T: Send,
    F: Fn(&DumpFile, Snapshot) -> Result<T, ReadError> + Sync,
{
    let work = || -> Result<Vec<T>, ReadError> {
        let per_file: Vec<Result<Vec<T>, ReadError>> = files
            .par_iter()
            .map(|file| {
                let mut out = Vec::new();
                file.read(|s| {
                    out.push(reduce(file, s)?);
                    Ok(())
                })?;
                file_done();
                Ok(out)
            })
            .collect();
        let mut all = Vec::new();
        for r in per_file {
            all.extend(r?);
        }
        Ok(all)
    };
    match threads {
        None => work(),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(|e| {
                    ReadError::new(
                        Path::new("."),
                        Location::File,
                        format!("cannot start {n} reader threads: {e}"),
                    )
                })?;
            pool.install(work)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_series_come_from_liggghts_file_names() {
        let f = DumpFile::new("post/dump12000.vtk".into());
        assert_eq!(f.step_from_name().unwrap(), 12000);
        assert_eq!(f.series(), "dump");
        let m = DumpFile::new("mesh_floor_500.vtp".into());
        assert_eq!(
            (m.step_from_name().unwrap(), m.series(), m.format),
            (500, "mesh_floor".into(), Format::Xml)
        );
        assert!(DumpFile::new("a/noname.vtk".into())
            .step_from_name()
            .is_err());
        assert_eq!(DumpFile::new("d.txt.gz".into()).format, Format::Text);
    }
}
