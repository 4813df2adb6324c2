//! `Labels-GameState.json`: the ground truth of one sequence.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;

use super::json::{parse_document, parse_fragment, read_bytes, write_json};
use super::records::{
    BboxImage, BboxPitch, JsonScalar, NormalizedPoint, PersonRecord, RecordAttributes,
};
use super::DatasetError;
use crate::geom::Camera;
use crate::pitch::PitchClass;
use crate::state::Role;

fn default_im_dir() -> String {
    "img1".into()
}

fn default_im_ext() -> String {
    ".jpg".into()
}

/// `info`: sequence metadata. Fields the dataset carries beyond these are accepted and dropped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequenceInfo {
    pub name: String,
    /// Folder of the frames, relative to the sequence folder (default "img1").
    #[serde(default = "default_im_dir")]
    pub im_dir: String,
    pub frame_rate: f64,
    pub seq_length: u32,
    /// Frame file extension (default ".jpg").
    #[serde(default = "default_im_ext")]
    pub im_ext: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
}

/// One entry of `images`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImageInfo {
    pub image_id: String,
    pub file_name: String,
    pub width: u32,
    pub height: u32,
    #[serde(default)]
    pub is_labeled: bool,
    pub has_labeled_person: bool,
    pub has_labeled_pitch: bool,
    pub has_labeled_camera: bool,
    #[serde(default)]
    pub ignore_regions_x: Vec<serde_json::Value>,
    #[serde(default)]
    pub ignore_regions_y: Vec<serde_json::Value>,
}

impl ImageInfo {
    /// Frames the official evaluator scores: all three `has_labeled_*` flags set
    /// (`is_labeled` is not read).
    pub fn is_scored(&self) -> bool {
        self.has_labeled_person && self.has_labeled_pitch && self.has_labeled_camera
    }
}

/// One entry of `categories`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Category {
    pub supercategory: String,
    pub id: u32,
    pub name: String,
    /// The pitch category lists its line classes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lines: Option<Vec<String>>,
}

/// A pitch annotation (supercategory "pitch", category 5): the visible marking classes as
/// polylines of normalised image points.
#[derive(Debug, Clone, PartialEq)]
pub struct PitchAnnotation {
    pub id: Option<JsonScalar>,
    pub image_id: String,
    pub category_id: JsonScalar,
    pub lines: BTreeMap<PitchClass, Vec<NormalizedPoint>>,
    /// Lines under other names ("Line unknown", "Goal unknown"), kept as read.
    pub other_lines: BTreeMap<String, Vec<NormalizedPoint>>,
}

/// A camera annotation (supercategory "camera", category 6).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraAnnotation {
    pub id: Option<JsonScalar>,
    pub image_id: String,
    pub category_id: JsonScalar,
    pub parameters: Camera,
}

/// The whole ground truth of one sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    pub info: SequenceInfo,
    pub images: Vec<ImageInfo>,
    pub categories: Vec<Category>,
    /// Person and ball annotations (supercategory "object"), in file order.
    pub persons: Vec<PersonRecord>,
    pub pitches: Vec<PitchAnnotation>,
    pub cameras: Vec<CameraAnnotation>,
}

#[derive(Deserialize)]
struct RawLabels<'a> {
    info: SequenceInfo,
    images: Vec<ImageInfo>,
    categories: Vec<Category>,
    #[serde(borrow)]
    annotations: Vec<&'a RawValue>,
}

/// Every annotation kind in one struct, for the single-pass fast path.
#[derive(Deserialize)]
struct FastAnnotation {
    supercategory: String,
    #[serde(default)]
    id: Option<JsonScalar>,
    image_id: String,
    #[serde(default)]
    track_id: Option<u64>,
    #[serde(default)]
    category_id: Option<JsonScalar>,
    #[serde(default)]
    attributes: Option<RecordAttributes>,
    #[serde(default)]
    bbox_image: Option<BboxImage>,
    #[serde(default)]
    bbox_pitch: Option<BboxPitch>,
    #[serde(default)]
    confidence: Option<f64>,
    #[serde(default)]
    lines: Option<BTreeMap<String, Vec<NormalizedPoint>>>,
    #[serde(default)]
    parameters: Option<Camera>,
}

#[derive(Deserialize)]
struct FastLabels {
    info: SequenceInfo,
    images: Vec<ImageInfo>,
    categories: Vec<Category>,
    annotations: Vec<FastAnnotation>,
}

#[derive(Deserialize)]
struct Supercategory {
    supercategory: Option<String>,
}

#[derive(Deserialize)]
struct RawPitch {
    #[serde(default)]
    id: Option<JsonScalar>,
    image_id: String,
    category_id: JsonScalar,
    lines: BTreeMap<String, Vec<NormalizedPoint>>,
}

#[derive(Deserialize)]
struct RawCamera {
    #[serde(default)]
    id: Option<JsonScalar>,
    image_id: String,
    category_id: JsonScalar,
    parameters: Camera,
}

/// Reads the supercategory of each element of an annotation list, naming the path on error.
pub(crate) fn supercategory_of(
    file: &Path,
    path: &str,
    raw: &RawValue,
) -> Result<String, DatasetError> {
    let s: Supercategory = parse_fragment(file, path, raw.get())?;
    s.supercategory.ok_or_else(|| {
        DatasetError::invalid(file, format!("{path}.supercategory"), "missing field")
    })
}

/// Reads and validates a `Labels-GameState.json`.
///
/// Errors name the file and the JSON path: malformed JSON, missing or mistyped fields, unknown
/// roles, teams or pitch classes, jerseys that are not decimal strings, duplicate image ids,
/// image ids that are not integers, and a null `bbox_pitch` on a scored frame.
pub fn read_labels(file: &Path) -> Result<Labels, DatasetError> {
    let bytes = read_bytes(file)?;
    if let Some(labels) = read_labels_fast(file, &bytes) {
        return Ok(labels);
    }
    read_labels_careful(file, &bytes)
}

/// Fast path: one typed pass over the whole file. `None` when anything is unusual; the careful
/// path then decides (and words the error).
fn read_labels_fast(file: &Path, bytes: &[u8]) -> Option<Labels> {
    let raw: FastLabels = serde_json::from_slice(bytes).ok()?;
    let scored = check_images(file, &raw.images).ok()?;
    let mut persons = Vec::with_capacity(raw.annotations.len());
    let mut pitches = Vec::new();
    let mut cameras = Vec::new();
    for (i, a) in raw.annotations.into_iter().enumerate() {
        match a.supercategory.as_str() {
            "object" => {
                let p = PersonRecord {
                    id: a.id,
                    image_id: a.image_id,
                    track_id: a.track_id?,
                    supercategory: a.supercategory,
                    category_id: a.category_id?,
                    attributes: a.attributes?,
                    bbox_image: a.bbox_image,
                    bbox_pitch: a.bbox_pitch,
                    confidence: a.confidence,
                };
                check_person(file, i, &p, &scored).ok()?;
                persons.push(p);
            }
            "pitch" => {
                let (lines, other_lines) = split_lines(a.lines?);
                pitches.push(PitchAnnotation {
                    id: a.id,
                    image_id: a.image_id,
                    category_id: a.category_id?,
                    lines,
                    other_lines,
                });
            }
            "camera" => cameras.push(CameraAnnotation {
                id: a.id,
                image_id: a.image_id,
                category_id: a.category_id?,
                parameters: a.parameters?.with_rotation_from_angles_if_missing(),
            }),
            _ => return None,
        }
    }
    Some(Labels {
        info: raw.info,
        images: raw.images,
        categories: raw.categories,
        persons,
        pitches,
        cameras,
    })
}

/// Image ids unique and integer; returns the scored ones.
fn check_images<'a>(
    file: &Path,
    images: &'a [ImageInfo],
) -> Result<HashSet<&'a str>, DatasetError> {
    let mut scored = HashSet::new();
    let mut seen = HashSet::new();
    for (i, img) in images.iter().enumerate() {
        if !seen.insert(img.image_id.as_str()) {
            return Err(DatasetError::invalid(
                file,
                format!("images[{i}].image_id"),
                format!("duplicate image id {:?}", img.image_id),
            ));
        }
        if frame_order_key(&img.image_id).is_none() {
            return Err(DatasetError::invalid(
                file,
                format!("images[{i}].image_id"),
                format!("image id {:?} is not an integer", img.image_id),
            ));
        }
        if img.is_scored() {
            scored.insert(img.image_id.as_str());
        }
    }
    Ok(scored)
}

/// Careful path: annotation by annotation (in parallel), every error with its JSON path.
fn read_labels_careful(file: &Path, bytes: &[u8]) -> Result<Labels, DatasetError> {
    let raw: RawLabels = parse_document(file, bytes)?;
    let scored = check_images(file, &raw.images)?;

    let parsed: Vec<Result<Annotation, DatasetError>> = raw
        .annotations
        .par_iter()
        .enumerate()
        .map(|(i, ann)| parse_annotation(file, i, ann))
        .collect();
    let mut persons = Vec::with_capacity(parsed.len());
    let mut pitches = Vec::new();
    let mut cameras = Vec::new();
    for (i, ann) in parsed.into_iter().enumerate() {
        match ann? {
            Annotation::Person(p) => {
                check_person(file, i, &p, &scored)?;
                persons.push(p);
            }
            Annotation::Pitch(p) => pitches.push(p),
            Annotation::Camera(c) => cameras.push(c),
        }
    }

    Ok(Labels {
        info: raw.info,
        images: raw.images,
        categories: raw.categories,
        persons,
        pitches,
        cameras,
    })
}

enum Annotation {
    Person(PersonRecord),
    Pitch(PitchAnnotation),
    Camera(CameraAnnotation),
}

/// Parses `annotations[i]`. Nearly all annotations are persons, so that parse is tried first;
/// the supercategory decides otherwise (and words the error).
fn parse_annotation(file: &Path, i: usize, ann: &RawValue) -> Result<Annotation, DatasetError> {
    if let Ok(p) = serde_json::from_str::<PersonRecord>(ann.get()) {
        if p.supercategory == "object" {
            return Ok(Annotation::Person(p));
        }
    }
    let path = format!("annotations[{i}]");
    match supercategory_of(file, &path, ann)?.as_str() {
        "object" => Ok(Annotation::Person(parse_fragment(file, &path, ann.get())?)),
        "pitch" => {
            let p: RawPitch = parse_fragment(file, &path, ann.get())?;
            let (lines, other_lines) = split_lines(p.lines);
            Ok(Annotation::Pitch(PitchAnnotation {
                id: p.id,
                image_id: p.image_id,
                category_id: p.category_id,
                lines,
                other_lines,
            }))
        }
        "camera" => {
            let c: RawCamera = parse_fragment(file, &path, ann.get())?;
            Ok(Annotation::Camera(CameraAnnotation {
                id: c.id,
                image_id: c.image_id,
                category_id: c.category_id,
                parameters: c.parameters.with_rotation_from_angles_if_missing(),
            }))
        }
        other => Err(DatasetError::invalid(
            file,
            format!("{path}.supercategory"),
            format!("unknown supercategory {other:?} (expected object, pitch or camera)"),
        )),
    }
}

/// Line polylines by class: the 26 pitch classes, and other names (sn-calibration also has
/// "Line unknown" and "Goal unknown"), kept as read.
type SplitLines = (
    BTreeMap<PitchClass, Vec<NormalizedPoint>>,
    BTreeMap<String, Vec<NormalizedPoint>>,
);

fn split_lines(raw: BTreeMap<String, Vec<NormalizedPoint>>) -> SplitLines {
    let mut lines = BTreeMap::new();
    let mut other = BTreeMap::new();
    for (name, pts) in raw {
        match name.parse::<PitchClass>() {
            Ok(class) => {
                lines.insert(class, pts);
            }
            Err(_) => {
                other.insert(name, pts);
            }
        }
    }
    (lines, other)
}

/// What a ground-truth person annotation needs beyond its JSON shape.
fn check_person(
    file: &Path,
    i: usize,
    p: &PersonRecord,
    scored: &HashSet<&str>,
) -> Result<(), DatasetError> {
    let path = format!("annotations[{i}]");
    if p.attributes.role != Role::Ball && scored.contains(p.image_id.as_str()) {
        match &p.bbox_pitch {
            None => {
                return Err(DatasetError::invalid(
                    file,
                    format!("{path}.bbox_pitch"),
                    format!("null on scored image {}", p.image_id),
                ))
            }
            Some(b) if !b.is_finite() => {
                return Err(DatasetError::invalid(
                    file,
                    format!("{path}.bbox_pitch"),
                    "not finite",
                ))
            }
            _ => {}
        }
    }
    Ok(())
}

/// The integer the official evaluator sorts frames by: the image id after its last '_'.
pub fn frame_order_key(image_id: &str) -> Option<u64> {
    image_id.rsplit('_').next()?.parse().ok()
}

#[derive(Serialize)]
struct LinesOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    id: &'a Option<JsonScalar>,
    image_id: &'a str,
    supercategory: &'static str,
    category_id: &'a JsonScalar,
    lines: BTreeMap<&'a str, &'a Vec<NormalizedPoint>>,
}

#[derive(Serialize)]
struct CameraOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    id: &'a Option<JsonScalar>,
    image_id: &'a str,
    supercategory: &'static str,
    category_id: &'a JsonScalar,
    parameters: &'a Camera,
}

#[derive(Serialize)]
#[serde(untagged)]
enum AnnotationOut<'a> {
    Person(&'a PersonRecord),
    Pitch(LinesOut<'a>),
    Camera(CameraOut<'a>),
}

#[derive(Serialize)]
struct LabelsOut<'a> {
    info: &'a SequenceInfo,
    images: &'a [ImageInfo],
    annotations: Vec<AnnotationOut<'a>>,
    categories: &'a [Category],
}

/// Writes a `Labels-GameState.json` atomically (persons, then pitch, then camera annotations).
pub fn write_labels(file: &Path, labels: &Labels) -> Result<(), DatasetError> {
    let mut annotations: Vec<AnnotationOut> =
        labels.persons.iter().map(AnnotationOut::Person).collect();
    annotations.extend(labels.pitches.iter().map(|p| {
        AnnotationOut::Pitch(LinesOut {
            id: &p.id,
            image_id: &p.image_id,
            supercategory: "pitch",
            category_id: &p.category_id,
            lines: p
                .lines
                .iter()
                .map(|(c, v)| (c.name(), v))
                .chain(p.other_lines.iter().map(|(n, v)| (n.as_str(), v)))
                .collect(),
        })
    }));
    annotations.extend(labels.cameras.iter().map(|c| {
        AnnotationOut::Camera(CameraOut {
            id: &c.id,
            image_id: &c.image_id,
            supercategory: "camera",
            category_id: &c.category_id,
            parameters: &c.parameters,
        })
    }));
    write_json(
        file,
        &LabelsOut {
            info: &labels.info,
            images: &labels.images,
            annotations,
            categories: &labels.categories,
        },
    )
}

impl Labels {
    /// The standard category list (the evaluator never reads it; the dataset carries it).
    pub fn standard_categories() -> Vec<Category> {
        let obj = |id: u32, name: &str| Category {
            supercategory: "object".into(),
            id,
            name: name.into(),
            lines: None,
        };
        vec![
            obj(1, "player"),
            obj(2, "goalkeeper"),
            obj(3, "referee"),
            obj(4, "ball"),
            Category {
                supercategory: "pitch".into(),
                id: 5,
                name: "pitch".into(),
                lines: Some(
                    PitchClass::ALL
                        .iter()
                        .map(|c| c.name().to_string())
                        .collect(),
                ),
            },
            Category {
                supercategory: "camera".into(),
                id: 6,
                name: "camera".into(),
                lines: None,
            },
            obj(7, "other"),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::eval_cases::{generate_case, EvalCaseParams};

    #[test]
    fn fast_and_careful_paths_agree() {
        let dir = tempfile::tempdir().unwrap();
        for index in 0..10 {
            let case = generate_case(21, index, &EvalCaseParams::default());
            for s in &case.sequences {
                let file = dir.path().join(format!("{index}-{}.json", s.name));
                write_labels(&file, &s.labels).unwrap();
                let bytes = std::fs::read(&file).unwrap();
                let fast =
                    read_labels_fast(&file, &bytes).expect("fast path takes generated files");
                let careful = read_labels_careful(&file, &bytes).unwrap();
                assert_eq!(fast, careful);
                assert_eq!(fast, s.labels);
            }
        }
    }
}
