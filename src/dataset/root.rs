//! Dataset roots: `ROOT/<split>/SNGS-XXX/{img1/, Labels-GameState.json}` for ground truth and
//! `ROOT/SoccerNetGS-<split>/<tracker>/SNGS-XXX.json` for predictions.

use std::fs;
use std::path::{Path, PathBuf};

use super::image_id::{sequence_number, Split};
use super::DatasetError;

/// Ground-truth file name inside a sequence folder.
pub const LABELS_FILE: &str = "Labels-GameState.json";

/// One sequence folder of a split.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceDir {
    /// Folder name, e.g. "SNGS-021".
    pub name: String,
    pub path: PathBuf,
}

impl SequenceDir {
    pub fn labels_path(&self) -> PathBuf {
        self.path.join(LABELS_FILE)
    }

    /// A MOT-format sequence (SoccerNet-Tracking): `gt/gt.txt` and no `Labels-GameState.json`.
    pub fn is_mot(&self) -> bool {
        !self.labels_path().is_file() && super::mot::is_mot_sequence(&self.path)
    }

    /// The number in the folder name (21 for "SNGS-021").
    pub fn number(&self) -> Option<u32> {
        sequence_number(&self.name)
    }
}

/// The sequences of `root/<split>`: every sub-folder (hidden ones aside), sorted by name. As
/// in the official evaluator, a sub-folder without a `Labels-GameState.json` is an error (unless
/// it is a MOT-format sequence with `gt/gt.txt`), and so are an empty split and a missing
/// folder.
pub fn sequence_dirs(root: &Path, split: Split) -> Result<Vec<SequenceDir>, DatasetError> {
    let dir = root.join(split.as_str());
    let entries = fs::read_dir(&dir).map_err(|e| DatasetError::io(&dir, e))?;
    let mut seqs = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| DatasetError::io(&dir, e))?;
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if !path.is_dir() || name.starts_with('.') {
            continue;
        }
        if !path.join(LABELS_FILE).is_file() && !super::mot::is_mot_sequence(&path) {
            return Err(DatasetError::Layout {
                dir: path,
                reason: format!(
                    "sequence folder without a {LABELS_FILE} (or a MOT {})",
                    super::mot::MOT_GT_FILE
                ),
            });
        }
        seqs.push(SequenceDir { name, path });
    }
    seqs.sort_by(|a, b| a.name.cmp(&b.name));
    if seqs.is_empty() {
        return Err(DatasetError::Layout {
            dir,
            reason: format!("no sequence folder with a {LABELS_FILE} or a MOT gt/gt.txt"),
        });
    }
    Ok(seqs)
}

/// Where the predictions of `tracker` for sequence `seq` live.
pub fn prediction_path(root: &Path, split: Split, tracker: &str, seq: &str) -> PathBuf {
    root.join(format!("SoccerNetGS-{}", split.as_str()))
        .join(tracker)
        .join(format!("{seq}.json"))
}
