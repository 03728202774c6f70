//! Output files that are never left half-written: each is written to a temporary file beside
//! its destination and renamed into place only once complete.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// How temporary files start: what a killed writer leaves behind is found by it.
const PARTIAL: &str = ".partial-";

/// Temporary sibling of `path`, in the same directory so that the final rename is atomic; it
/// keeps the extension, which some writers use to pick the format.
pub fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!("{PARTIAL}{}-{name}", std::process::id()))
}

/// Removes the temporary files in `dir` (not below it) that a writer killed mid-write left:
/// those of processes no longer running (a temporary file names its writer's process id), so
/// that a writer still at work beside this one keeps its own.
pub fn remove_partials(dir: &Path) -> io::Result<()> {
    let entries = match fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(PARTIAL) else {
            continue;
        };
        let writer = rest.split('-').next().unwrap_or("");
        let alive = writer
            .parse::<u32>()
            .is_ok_and(|pid| pid != std::process::id() && Path::new("/proc").join(writer).exists());
        if !alive {
            fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

/// Writes `path` through `fill`; on any error the destination is untouched and the partial
/// file removed.
pub fn write_atomic<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir)?;
    }
    let tmp = temp_sibling(path);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        w.flush()?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    match result.and_then(|()| fs::rename(&tmp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(io::Error::new(e.kind(), format!("{}: {e}", path.display())))
        }
    }
}

/// Writes directory `dir` through `fill`, which fills a temporary sibling directory that then
/// replaces `dir` whole; on any error `dir` is untouched and the sibling removed.
pub fn write_dir_atomic<F>(dir: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&Path) -> io::Result<()>,
{
    let tmp = temp_sibling(dir);
    let result = (|| {
        let _ = fs::remove_dir_all(&tmp);
        fs::create_dir_all(&tmp)?;
        fill(&tmp)?;
        if dir.exists() {
            fs::remove_dir_all(dir)?;
        }
        fs::rename(&tmp, dir)
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    result.map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", dir.display())))
}

/// Writes a CSV file atomically: `header` then one row per record.
pub fn write_csv<I, R>(path: &Path, header: &[&str], rows: I) -> io::Result<()>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator,
    R::Item: AsRef<[u8]>,
{
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(header)?;
        for row in rows {
            csv.write_record(row)?;
        }
        csv.flush()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_no_file_and_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        fs::write(&path, "old").unwrap();
        let err = write_atomic(&path, |w| {
            w.write_all(b"new, half")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(err.is_err());
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn the_partial_files_of_dead_writers_are_removed_and_a_live_writers_kept() {
        let dir = tempfile::tempdir().unwrap();
        let file = |name: &str| {
            fs::write(dir.path().join(name), "x").unwrap();
            name.to_string()
        };
        // Process 1 always runs; no process has the largest id.
        let live = file(&format!("{PARTIAL}1-summary.json"));
        file(&format!("{PARTIAL}{}-summary.json", u32::MAX));
        file(&format!("{PARTIAL}{}-a.csv", std::process::id()));
        file(&format!("{PARTIAL}unnamed"));
        let output = file("summary.json");
        remove_partials(dir.path()).unwrap();
        let mut left: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, [live, output]);
    }

    #[test]
    fn csv_rows_land_complete() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/b.csv");
        write_csv(&path, &["x", "y"], [["1", "2"], ["3", ""]]).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "x,y\n1,2\n3,\n");
    }
}
