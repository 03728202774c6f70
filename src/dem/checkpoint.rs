//! A run's checkpoint: the engine's state and what the run has recorded so far, in one file
//! written atomically, so that a run stopped at any moment (killed, out of time, machine
//! restarted) resumes from its last checkpoint and ends with the outputs an uninterrupted run
//! writes, bit for bit (same build, any number of threads).

use super::engine::{Engine, State};
use crate::output::write_atomic;
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The checkpoint's name in a run's output directory.
pub const FILE: &str = "checkpoint.bin";

/// Changes whenever what a checkpoint holds changes: an older file is refused, not misread.
const FORMAT: u32 = 2;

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
    let bytes = postcard::to_stdvec(&checkpoint).map_err(std::io::Error::other)?;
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
    if head(path, &bytes)?.scene != scene {
        return Err(unusable(
            path,
            "written for another scene (the scene changed since the run started): restore the scene, or run without resuming".into(),
        ));
    }
    let checkpoint: Checkpoint<R> = postcard::from_bytes(&bytes)
        .map_err(|e| unusable(path, format!("damaged checkpoint ({e})")))?;
    Ok(Some((checkpoint.engine, checkpoint.record)))
}

/// The text of the scene the checkpoint at `path` was written for.
pub fn scene_of(path: &Path) -> Result<String, CheckpointError> {
    Ok(head(path, &std::fs::read(path)?)?.scene)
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
        return Err(unusable(
            path,
            format!(
                "checkpoint format {} where this wetdem writes {FORMAT}: run without resuming",
                head.format
            ),
        ));
    }
    Ok(head)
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
    use crate::dem::scene::Scene;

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
        assert!(
            e.contains("other.bin") && e.contains("not a wetdem checkpoint"),
            "{e}"
        );
    }
}
