//! Prediction files in the official layout: `{"predictions": [...]}`.

use std::collections::HashSet;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;

use super::image_id::ImageId;
use super::json::{parse_document, parse_fragment, read_bytes, write_json};
use super::labels::supercategory_of;
use super::records::PersonRecord;
use super::DatasetError;

/// The contents of one prediction file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Predictions {
    /// The "object" predictions, in file order.
    pub records: Vec<PersonRecord>,
    /// Entries with another supercategory (the official evaluator skips them too).
    pub skipped_non_object: usize,
}

#[derive(Deserialize)]
struct RawPredictions {
    predictions: Vec<Box<RawValue>>,
}

#[derive(Serialize)]
struct PredictionsOut<'a> {
    predictions: &'a [PersonRecord],
}

/// Reads a prediction file. Each "object" entry needs `image_id` (string), `track_id`
/// (non-negative integer), `category_id` (any value), `attributes` with all three keys; the
/// boxes are optional here (the evaluator checks the one it needs on the frames it scores).
pub fn read_predictions(file: &Path) -> Result<Predictions, DatasetError> {
    let bytes = read_bytes(file)?;
    let raw: RawPredictions = parse_document(file, &bytes)?;
    let mut out = Predictions::default();
    out.records.reserve(raw.predictions.len());
    for (i, p) in raw.predictions.iter().enumerate() {
        let path = format!("predictions[{i}]");
        if supercategory_of(file, &path, p)? != "object" {
            out.skipped_non_object += 1;
            continue;
        }
        let rec: PersonRecord = parse_fragment(file, &path, p.get())?;
        if let Some(c) = rec.confidence {
            if !c.is_finite() {
                return Err(DatasetError::invalid(
                    file,
                    format!("{path}.confidence"),
                    "not finite",
                ));
            }
        }
        out.records.push(rec);
    }
    Ok(out)
}

/// Writes a prediction file atomically, after checking what the official evaluator needs:
/// 10-digit string image ids, supercategory "object", all six `bbox_pitch` keys (finite), and
/// track ids unique within each image.
pub fn write_predictions(file: &Path, records: &[PersonRecord]) -> Result<(), DatasetError> {
    let mut seen = HashSet::new();
    for (i, r) in records.iter().enumerate() {
        let path = format!("predictions[{i}]");
        if ImageId::parse(&r.image_id).is_none() {
            return Err(DatasetError::invalid(
                file,
                format!("{path}.image_id"),
                format!("{:?} is not a 10-digit image id", r.image_id),
            ));
        }
        if r.supercategory != "object" {
            return Err(DatasetError::invalid(
                file,
                format!("{path}.supercategory"),
                "predictions must have supercategory \"object\"",
            ));
        }
        match &r.bbox_pitch {
            Some(b) if b.is_finite() => {}
            _ => {
                return Err(DatasetError::invalid(
                    file,
                    format!("{path}.bbox_pitch"),
                    "missing or not finite",
                ))
            }
        }
        if !seen.insert((r.image_id.as_str(), r.track_id)) {
            return Err(DatasetError::invalid(
                file,
                format!("{path}.track_id"),
                format!(
                    "track id {} appears twice in image {}",
                    r.track_id, r.image_id
                ),
            ));
        }
    }
    write_json(
        file,
        &PredictionsOut {
            predictions: records,
        },
    )
}
