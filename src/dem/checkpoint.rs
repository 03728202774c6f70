//! A run's checkpoint: the engine's state and what the run has recorded so far, in one file
//! written atomically, so that a run stopped at any moment (killed, out of time, machine
//! restarted) resumes from its last checkpoint and ends with the outputs an uninterrupted run
//! writes, bit for bit (same build, any number of threads).

use super::engine::{Engine, State};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use wetdem_core::output::write_atomic;

/// The checkpoint's name in a run's output directory.
pub const FILE: &str = "checkpoint.bin";

/// Changes whenever what a checkpoint holds changes: an older file is refused, not misread.
const FORMAT: u32 = 3;

/// The CRC-32 of the body follows it: a file cut short (a full disk, a copy stopped half-way)
/// or damaged is refused, not resumed from.
const CHECKSUM_LEN: usize = 4;

#[derive(Serialize, Deserialize)]
struct Checkpoint<R> {
    format: u32,
    /// The scene's text: a checkpoint resumes only the scene that wrote it.
    scene: String,
    engine: State,
    record: R,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{}: {reason}", path.display())]
    Unusable { path: PathBuf, reason: String },
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// Writes `engine`'s state and `record` to `path`, replacing the previous checkpoint only once
/// the new one is complete.
pub fn save<R: Serialize>(
    path: &Path,
    scene: &str,
    engine: &Engine,
    record: &R,
) -> std::io::Result<()> {
    let checkpoint = Checkpoint {
        format: FORMAT,
        scene: scene.to_string(),
        engine: engine.state(),
        record,
    };
    let mut bytes = postcard::to_stdvec(&checkpoint).map_err(std::io::Error::other)?;
    bytes.extend_from_slice(&crc32fast::hash(&bytes).to_le_bytes());
    write_atomic(path, |w| w.write_all(&bytes))
}

/// The checkpoint at `path` of the scene whose text is `scene`, `None` when there is none.
pub fn load<R: DeserializeOwned>(
    path: &Path,
    scene: &str,
) -> Result<Option<(State, R)>, CheckpointError> {
    let bytes = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    let body = checked_body(path, &bytes)?;
    if head(path, body)?.scene != scene {
        return Err(unusable(
            path,
            "written for another scene (the scene changed since the run started): restore the scene, or run without resuming".into(),
        ));
    }
    let checkpoint: Checkpoint<R> = postcard::from_bytes(body)
        .map_err(|e| unusable(path, format!("damaged checkpoint ({e})")))?;
    Ok(Some((checkpoint.engine, checkpoint.record)))
}

/// The text of the scene the checkpoint at `path` was written for.
pub fn scene_of(path: &Path) -> Result<String, CheckpointError> {
    let bytes = std::fs::read(path)?;
    Ok(head(path, checked_body(path, &bytes)?)?.scene)
}

/// The body of a checkpoint file whose checksum matches.
fn checked_body<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a [u8], CheckpointError> {
    let split = bytes.len().checked_sub(CHECKSUM_LEN);
    let (body, sum) = split.map_or((&[][..], &[][..]), |at| bytes.split_at(at));
    if sum.len() == CHECKSUM_LEN && crc32fast::hash(body).to_le_bytes() == sum {
        return Ok(body);
    }
    // An older format, written without a checksum, is named as such, not as damage.
    if let Ok(head) = postcard::from_bytes::<Head>(bytes) {
        if head.format < FORMAT {
            return Err(format_error(path, head.format));
        }
    }
    Err(unusable(
        path,
        format!(
            "damaged or cut short ({} bytes, its checksum does not match): run without resuming",
            bytes.len()
        ),
    ))
}

#[derive(Deserialize)]
struct Head {
    format: u32,
    scene: String,
}

fn head(path: &Path, bytes: &[u8]) -> Result<Head, CheckpointError> {
    let head: Head = postcard::from_bytes(bytes)
        .map_err(|e| unusable(path, format!("not a wetdem checkpoint ({e})")))?;
    if head.format != FORMAT {
        return Err(format_error(path, head.format));
    }
    Ok(head)
}

fn format_error(path: &Path, format: u32) -> CheckpointError {
    unusable(
        path,
        format!(
            "checkpoint format {format} where this wetdem writes {FORMAT}: run without resuming"
        ),
    )
}

fn unusable(path: &Path, reason: String) -> CheckpointError {
    CheckpointError::Unusable {
        path: path.to_path_buf(),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn a_checkpoint_names_its_scene_and_a_file_that_is_none_is_refused_by_path() {
        let dir = tempfile::tempdir().unwrap();
        let scene = Scene::builtin();
        let engine = scene.engine(1).unwrap();
        let path = dir.path().join(FILE);
        save(&path, &scene.source, &engine, &7u32).unwrap();
        assert_eq!(scene_of(&path).unwrap(), scene.source);
        let (_, record): (State, u32) = load(&path, &scene.source).unwrap().unwrap();
        assert_eq!(record, 7);

        let other = dir.path().join("other.bin");
        std::fs::write(&other, b"\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff").unwrap();
        let e = scene_of(&other).unwrap_err().to_string();
        assert!(e.contains("other.bin") && e.contains("damaged"), "{e}");
    }

    /// A checkpoint cut short at any length, or with any one byte changed, is refused with its
    /// path named; never resumed from, never a panic.
    #[test]
    fn a_checkpoint_cut_short_or_damaged_anywhere_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let scene = Scene::builtin();
        let engine = scene.engine(1).unwrap();
        let path = dir.path().join(FILE);
        save(&path, &scene.source, &engine, &vec![1.5f64; 100]).unwrap();
        let whole = std::fs::read(&path).unwrap();
        let damaged = dir.path().join("damaged.bin");
        let refused = |bytes: &[u8], what: &str| {
            std::fs::write(&damaged, bytes).unwrap();
            match load::<Vec<f64>>(&damaged, &scene.source) {
                Err(CheckpointError::Unusable { path, reason }) => {
                    assert_eq!(path, damaged, "{what}");
                    assert!(reason.contains("damaged or cut short"), "{what}: {reason}");
                }
                Err(e) => panic!("{what}: {e}"),
                Ok(_) => panic!("{what}: resumed from"),
            }
        };
        // Every length below a few hundred bytes (the head), then a spread over the body.
        let n = whole.len();
        let lengths = (0..300.min(n)).chain((300..n).step_by((n / 997).max(1)));
        for len in lengths {
            refused(&whole[..len], &format!("cut at {len} of {n} bytes"));
        }
        for at in (0..n).step_by((n / 499).max(1)).chain([n - 1]) {
            let mut bytes = whole.clone();
            bytes[at] ^= 0x10;
            refused(&bytes, &format!("byte {at} of {n} changed"));
        }
        let (_, record): (State, Vec<f64>) = load(&path, &scene.source).unwrap().unwrap();
        assert_eq!(record, vec![1.5; 100]);
    }

    /// A checkpoint of an earlier format is named as such.
    #[test]
    fn an_older_format_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(FILE);
        let old = postcard::to_stdvec(&(2u32, "a scene".to_string(), 1u8)).unwrap();
        std::fs::write(&path, old).unwrap();
        let e = scene_of(&path).unwrap_err().to_string();
        assert!(
            e.contains("checkpoint format 2 where this wetdem writes 3"),
            "{e}"
        );
    }
}
