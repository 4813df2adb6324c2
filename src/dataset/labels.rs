//! `Labels-GameState.json`: the ground truth of one sequence.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;

use super::json::{parse_document, parse_fragment, read_bytes, write_json};
use super::records::{NormalizedPoint, PersonRecord};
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
    pub id: Option<serde_json::Value>,
    pub image_id: String,
    pub category_id: serde_json::Value,
    pub lines: BTreeMap<PitchClass, Vec<NormalizedPoint>>,
}

/// A camera annotation (supercategory "camera", category 6).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraAnnotation {
    pub id: Option<serde_json::Value>,
    pub image_id: String,
    pub category_id: serde_json::Value,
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
struct RawLabels {
    info: SequenceInfo,
    images: Vec<ImageInfo>,
    categories: Vec<Category>,
    annotations: Vec<Box<RawValue>>,
}

#[derive(Deserialize)]
struct Supercategory {
    supercategory: Option<String>,
}

#[derive(Deserialize)]
struct RawPitch {
    #[serde(default)]
    id: Option<serde_json::Value>,
    image_id: String,
    category_id: serde_json::Value,
    lines: BTreeMap<String, Vec<NormalizedPoint>>,
}

#[derive(Deserialize)]
struct RawCamera {
    #[serde(default)]
    id: Option<serde_json::Value>,
    image_id: String,
    category_id: serde_json::Value,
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
    let raw: RawLabels = parse_document(file, &bytes)?;

    let mut scored = std::collections::HashSet::new();
    let mut seen = std::collections::HashSet::new();
    for (i, img) in raw.images.iter().enumerate() {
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

    let mut persons = Vec::new();
    let mut pitches = Vec::new();
    let mut cameras = Vec::new();
    for (i, ann) in raw.annotations.iter().enumerate() {
        let path = format!("annotations[{i}]");
        match supercategory_of(file, &path, ann)?.as_str() {
            "object" => {
                let p: PersonRecord = parse_fragment(file, &path, ann.get())?;
                if p.id.is_none() {
                    return Err(DatasetError::invalid(
                        file,
                        format!("{path}.id"),
                        "missing field",
                    ));
                }
                if p.bbox_image.is_none() {
                    return Err(DatasetError::invalid(
                        file,
                        format!("{path}.bbox_image"),
                        "missing or null",
                    ));
                }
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
                persons.push(p);
            }
            "pitch" => {
                let p: RawPitch = parse_fragment(file, &path, ann.get())?;
                let mut lines = BTreeMap::new();
                for (name, pts) in p.lines {
                    let class: PitchClass =
                        name.parse().map_err(|e: crate::pitch::UnknownPitchClass| {
                            DatasetError::invalid(file, format!("{path}.lines"), e.to_string())
                        })?;
                    lines.insert(class, pts);
                }
                pitches.push(PitchAnnotation {
                    id: p.id,
                    image_id: p.image_id,
                    category_id: p.category_id,
                    lines,
                });
            }
            "camera" => {
                let c: RawCamera = parse_fragment(file, &path, ann.get())?;
                cameras.push(CameraAnnotation {
                    id: c.id,
                    image_id: c.image_id,
                    category_id: c.category_id,
                    parameters: c.parameters,
                });
            }
            other => {
                return Err(DatasetError::invalid(
                    file,
                    format!("{path}.supercategory"),
                    format!("unknown supercategory {other:?} (expected object, pitch or camera)"),
                ))
            }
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

/// The integer the official evaluator sorts frames by: the image id after its last '_'.
pub fn frame_order_key(image_id: &str) -> Option<u64> {
    image_id.rsplit('_').next()?.parse().ok()
}

#[derive(Serialize)]
struct LinesOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    id: &'a Option<serde_json::Value>,
    image_id: &'a str,
    supercategory: &'static str,
    category_id: &'a serde_json::Value,
    lines: BTreeMap<&'static str, &'a Vec<NormalizedPoint>>,
}

#[derive(Serialize)]
struct CameraOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    id: &'a Option<serde_json::Value>,
    image_id: &'a str,
    supercategory: &'static str,
    category_id: &'a serde_json::Value,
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
            lines: p.lines.iter().map(|(c, v)| (c.name(), v)).collect(),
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
