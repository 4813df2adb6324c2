//! Prediction files in the official layout: `{"predictions": [...]}`.

use std::collections::HashSet;
use std::path::Path;

use rayon::prelude::*;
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
struct RawPredictions<'a> {
    #[serde(borrow)]
    predictions: Vec<&'a RawValue>,
}

#[derive(Deserialize)]
struct TypedPredictions {
    predictions: Vec<PersonRecord>,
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
    // Fast path: one typed pass, valid when every entry is a well-formed object prediction.
    if let Ok(fast) = serde_json::from_slice::<TypedPredictions>(&bytes) {
        let clean = fast
            .predictions
            .iter()
            .all(|r| r.supercategory == "object" && r.confidence.is_none_or(|c| c.is_finite()));
        if clean {
            return Ok(Predictions {
                records: fast.predictions,
                skipped_non_object: 0,
            });
        }
    }
    // Careful path: entry by entry, skipping other supercategories and naming errors.
    let raw: RawPredictions = parse_document(file, &bytes)?;
    let parsed: Vec<Result<Option<PersonRecord>, DatasetError>> = raw
        .predictions
        .par_iter()
        .enumerate()
        .map(|(i, p)| parse_prediction(file, i, p))
        .collect();
    let mut out = Predictions::default();
    out.records.reserve(parsed.len());
    for rec in parsed {
        match rec? {
            Some(r) => out.records.push(r),
            None => out.skipped_non_object += 1,
        }
    }
    Ok(out)
}

/// `predictions[i]`: the record, or `None` for another supercategory.
fn parse_prediction(
    file: &Path,
    i: usize,
    p: &RawValue,
) -> Result<Option<PersonRecord>, DatasetError> {
    let rec = match serde_json::from_str::<PersonRecord>(p.get()) {
        Ok(r) if r.supercategory == "object" => r,
        _ => {
            let path = format!("predictions[{i}]");
            if supercategory_of(file, &path, p)? != "object" {
                return Ok(None);
            }
            parse_fragment(file, &path, p.get())?
        }
    };
    if let Some(c) = rec.confidence {
        if !c.is_finite() {
            return Err(DatasetError::invalid(
                file,
                format!("predictions[{i}].confidence"),
                "not finite",
            ));
        }
    }
    Ok(Some(rec))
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
