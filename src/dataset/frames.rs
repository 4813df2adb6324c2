//! Frame sources: a single image, a folder of frames, or a SoccerNet sequence (its `img1/`).

use std::path::{Path, PathBuf};

use super::DatasetError;

/// Image extensions read as frames.
pub const FRAME_EXTENSIONS: [&str; 3] = ["jpg", "jpeg", "png"];

fn is_frame(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| FRAME_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// The frames of one input, in name order: the file itself, the images of a folder, or the
/// images of `<folder>/img1` when the folder has an `img1` (a SoccerNet sequence). Name order
/// is frame order for zero-padded names such as SoccerNet's `000001.jpg`.
pub fn list_frames(input: &Path) -> Result<Vec<PathBuf>, DatasetError> {
    let meta = std::fs::metadata(input).map_err(|e| DatasetError::io(input, e))?;
    if meta.is_file() {
        if !is_frame(input) {
            return Err(DatasetError::Layout {
                dir: input.to_path_buf(),
                reason: format!("not an image (expected one of {FRAME_EXTENSIONS:?})"),
            });
        }
        return Ok(vec![input.to_path_buf()]);
    }
    let dir = if input.join("img1").is_dir() {
        input.join("img1")
    } else {
        input.to_path_buf()
    };
    let mut frames: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| DatasetError::io(&dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && is_frame(p))
        .collect();
    frames.sort();
    if frames.is_empty() {
        return Err(DatasetError::Layout {
            dir,
            reason: "no frames (.jpg, .jpeg or .png) in this folder".into(),
        });
    }
    Ok(frames)
}

/// Decodes one frame to RGB, naming the file on failure.
pub fn read_frame(path: &Path) -> Result<image::RgbImage, DatasetError> {
    let img = image::ImageReader::open(path)
        .map_err(|e| DatasetError::io(path, e))?
        .with_guessed_format()
        .map_err(|e| DatasetError::io(path, e))?
        .decode()
        .map_err(|e| DatasetError::Invalid {
            file: path.to_path_buf(),
            path: "image".into(),
            reason: e.to_string(),
        })?;
    Ok(img.to_rgb8())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_sequences_folders_and_files_and_names_bad_images() {
        let dir = tempfile::tempdir().unwrap();
        let seq = dir.path().join("SNGS-001");
        std::fs::create_dir_all(seq.join("img1")).unwrap();
        for n in ["000002.jpg", "000001.jpg"] {
            image::RgbImage::new(4, 4)
                .save(seq.join("img1").join(n))
                .unwrap();
        }
        std::fs::write(seq.join("img1").join("notes.txt"), "x").unwrap();
        let f = list_frames(&seq).unwrap();
        assert_eq!(f.len(), 2);
        assert!(f[0].ends_with("000001.jpg"));
        assert_eq!(list_frames(&f[1]).unwrap(), vec![f[1].clone()]);
        assert!(read_frame(&f[0]).is_ok());
        let bad = dir.path().join("bad.jpg");
        std::fs::write(&bad, b"not a jpeg").unwrap();
        let e = read_frame(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.jpg"), "{e}");
        let empty = dir.path().join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        assert!(list_frames(&empty).is_err());
    }
}
