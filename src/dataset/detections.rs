//! Per-image detection files (the output of `gsr detect`) and YOLO label files.
//!
//! A detection file is one JSON document per image:
//! `{"image": "000001.jpg", "width": 1920, "height": 1080, "detections": [{"x": .., "y": ..,
//! "w": .., "h": .., "score": .., "pitch": {"x": .., "y": ..}, "role": "player", "team": "left",
//! "jersey": "10"}]}`: boxes in pixels with a top-left origin, `pitch` (optional, absent or null)
//! the bottom-middle of the box on the pitch in metres (SoccerNet convention, DESIGN.md section
//! 3), `role` (optional) the role: `"other"` for a person whose feet are beyond the pitch lines
//! (staff, ball boys, photographers), else the still's own identification (`gsr detect` reads
//! each frame on its own: kits, positions and numbers of that frame only; see
//! `gsr::pipeline::identification::identify_frame`), absent when nothing identified it; `team`
//! (optional) `"left"` or `"right"`; `jersey` (optional) the number read, a decimal string.
//!
//! A YOLO label file has one line `class cx cy w h` per box, the centre and size normalised by
//! the image width and height (Ultralytics / Darknet convention); blank lines are skipped.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::json::{parse_document, read_bytes, write_json};
use super::DatasetError;
use crate::geom::{ImageBox, PitchPoint};

/// How people draw athlete boxes: the labelled box reaches this share of the body's height
/// above the head ... Measured as the gap between real labels and the detector's boxes (which
/// sit on the body's pixels, as on rendered frames), medians over matched athletes: DFL
/// `dfl/boxes` 0.044 above (0.037-0.059 on each of the 8 matches), SNMOT-060 0.014. The
/// renderer's labels leave it, the detector's boxes add it (`DetectParams::label_margin`).
pub const LABEL_TOP_MARGIN_RATIO: f64 = 0.03;

/// ... and this share of it beside the body on each side (the same measurement: DFL 0.012
/// left, 0.007 right; SNMOT-060 0.024 left, 0.000 right). The feet keep the bottom of the body
/// box: pitch positions are measured there.
pub const LABEL_SIDE_MARGIN_RATIO: f64 = 0.01;

/// A pitch position in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PitchXY {
    pub x: f64,
    pub y: f64,
}

/// One detected box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectionRecord {
    /// Top-left corner and size, pixels.
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
    /// Detector confidence.
    pub score: f64,
    /// Bottom-middle of the box on the pitch, metres; absent or null when unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<PitchXY>,
    /// The role (`other` beyond the lines, else the still's identification); absent when
    /// unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub role: Option<String>,
    /// The team side, `left` or `right`; absent when unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub team: Option<String>,
    /// The jersey number read, a decimal string; absent when none was read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jersey: Option<String>,
}

impl DetectionRecord {
    pub fn new(image_box: &ImageBox, score: f64, pitch: Option<PitchPoint>) -> Self {
        DetectionRecord {
            x: image_box.x_px,
            y: image_box.y_px,
            w: image_box.w_px,
            h: image_box.h_px,
            score,
            pitch: pitch.map(|p| PitchXY { x: p.x_m, y: p.y_m }),
            role: None,
            team: None,
            jersey: None,
        }
    }

    /// This record with the role, team and number of `a`.
    pub fn with_attributes(self, a: &crate::state::Attributes) -> Self {
        DetectionRecord {
            role: Some(a.role.as_str().to_string()),
            team: a.team.map(|t| t.as_str().to_string()),
            jersey: a.jersey.map(|j| j.to_string()),
            ..self
        }
    }

    /// The role guess, when it names a role (validated on reading).
    pub fn role(&self) -> Option<crate::state::Role> {
        self.role.as_deref().and_then(|r| r.parse().ok())
    }

    pub fn image_box(&self) -> ImageBox {
        ImageBox::new(self.x, self.y, self.w, self.h)
    }

    pub fn pitch_point(&self) -> Option<PitchPoint> {
        self.pitch.map(|p| PitchPoint::new(p.x, p.y))
    }
}

/// The detections of one image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectionFile {
    /// The image's file name (`000001.jpg`).
    pub image: String,
    /// Image size in pixels.
    pub width: u32,
    pub height: u32,
    pub detections: Vec<DetectionRecord>,
}

/// Reads and validates a detection file. Errors name the file and the JSON path: malformed
/// JSON, missing or mistyped fields, negative box sizes, a zero image size.
pub fn read_detection_file(file: &Path) -> Result<DetectionFile, DatasetError> {
    let bytes = read_bytes(file)?;
    let doc: DetectionFile = parse_document(file, &bytes)?;
    validate(file, &doc)?;
    Ok(doc)
}

/// Writes a detection file atomically (temp file + rename), after the reader's validation.
pub fn write_detection_file(file: &Path, doc: &DetectionFile) -> Result<(), DatasetError> {
    validate(file, doc)?;
    write_json(file, doc)
}

/// A text field, when present, must parse as a `T` (a role, team or jersey number); the error
/// names the field.
fn check_text<T: std::str::FromStr>(
    file: &Path,
    field: String,
    value: Option<&str>,
) -> Result<(), DatasetError>
where
    T::Err: std::fmt::Display,
{
    match value.map(str::parse::<T>) {
        Some(Err(e)) => Err(DatasetError::invalid(file, field, e.to_string())),
        _ => Ok(()),
    }
}

fn validate(file: &Path, doc: &DetectionFile) -> Result<(), DatasetError> {
    if doc.width == 0 || doc.height == 0 {
        return Err(DatasetError::invalid(
            file,
            if doc.width == 0 { "width" } else { "height" },
            "image size must be positive",
        ));
    }
    for (i, d) in doc.detections.iter().enumerate() {
        let fields = [
            ("x", d.x),
            ("y", d.y),
            ("w", d.w),
            ("h", d.h),
            ("score", d.score),
        ];
        for (name, v) in fields {
            if !v.is_finite() {
                return Err(DatasetError::invalid(
                    file,
                    format!("detections[{i}].{name}"),
                    "not finite",
                ));
            }
        }
        for (name, v) in [("w", d.w), ("h", d.h)] {
            if v < 0.0 {
                return Err(DatasetError::invalid(
                    file,
                    format!("detections[{i}].{name}"),
                    format!("negative box size {v}"),
                ));
            }
        }
        let field = |name: &str| format!("detections[{i}].{name}");
        check_text::<crate::state::Role>(file, field("role"), d.role.as_deref())?;
        check_text::<crate::state::Team>(file, field("team"), d.team.as_deref())?;
        check_text::<crate::state::JerseyNumber>(file, field("jersey"), d.jersey.as_deref())?;
        if let Some(p) = d.pitch {
            if !(p.x.is_finite() && p.y.is_finite()) {
                return Err(DatasetError::invalid(
                    file,
                    format!("detections[{i}].pitch"),
                    "not finite",
                ));
            }
        }
    }
    Ok(())
}

/// One YOLO label: its class and its box in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YoloBox {
    pub class: u32,
    pub image_box: ImageBox,
}

/// Reads a YOLO label file (`class cx cy w h` per line, normalised) and de-normalises the boxes
/// with the image size. Errors name the file and the line: a field count other than 5, a class
/// that is not a non-negative integer, a coordinate that is not a finite number, a negative size.
/// Coordinates outside [0, 1] are accepted (some exporters write them).
pub fn read_yolo_labels(
    file: &Path,
    width_px: u32,
    height_px: u32,
) -> Result<Vec<YoloBox>, DatasetError> {
    let bytes = read_bytes(file)?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| DatasetError::invalid(file, "(document)", format!("not UTF-8: {e}")))?;
    let (wf, hf) = (f64::from(width_px), f64::from(height_px));
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let at = || format!("line {}", n + 1);
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        if fields.len() != 5 {
            return Err(DatasetError::invalid(
                file,
                at(),
                format!(
                    "expected 5 fields `class cx cy w h`, found {}",
                    fields.len()
                ),
            ));
        }
        let class: u32 = fields[0].parse().map_err(|_| {
            DatasetError::invalid(
                file,
                at(),
                format!("class {:?} is not a non-negative integer", fields[0]),
            )
        })?;
        let mut v = [0.0f64; 4];
        for (k, name) in ["cx", "cy", "w", "h"].iter().enumerate() {
            let s = fields[k + 1];
            v[k] = match s.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(DatasetError::invalid(
                        file,
                        at(),
                        format!("{name} {s:?} is not a finite number"),
                    ))
                }
            };
        }
        let [cx, cy, w, h] = v;
        if w < 0.0 || h < 0.0 {
            return Err(DatasetError::invalid(file, at(), "negative box size"));
        }
        out.push(YoloBox {
            class,
            image_box: ImageBox::new((cx - w / 2.0) * wf, (cy - h / 2.0) * hf, w * wf, h * hf),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> DetectionFile {
        DetectionFile {
            image: "000001.jpg".into(),
            width: 1920,
            height: 1080,
            detections: vec![
                DetectionRecord::new(
                    &ImageBox::new(10.0, 20.0, 30.0, 60.0),
                    0.9,
                    Some(PitchPoint::new(-3.5, 12.25)),
                ),
                DetectionRecord::new(&ImageBox::new(100.0, 200.0, 25.0, 50.0), 0.4, None),
            ],
        }
    }

    #[test]
    fn detection_files_round_trip_and_pitch_may_be_absent_or_null() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("000001.json");
        write_detection_file(&p, &sample()).unwrap();
        assert_eq!(read_detection_file(&p).unwrap(), sample());
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(text.matches("pitch").count(), 1, "{text}");
        std::fs::write(
            &p,
            r#"{"image": "a.jpg", "width": 4, "height": 3, "detections": [
                {"x": 0, "y": 0, "w": 1, "h": 1, "score": 1, "pitch": null}]}"#,
        )
        .unwrap();
        let d = read_detection_file(&p).unwrap();
        assert_eq!(d.detections[0].pitch_point(), None);
        assert_eq!(
            d.detections[0].image_box(),
            ImageBox::new(0.0, 0.0, 1.0, 1.0)
        );
    }

    /// The role guess is written only when present, read back, and must name a role.
    #[test]
    fn a_role_round_trips_is_absent_when_none_and_must_be_a_role() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("000002.json");
        let mut doc = sample();
        doc.detections[1].role = Some("other".into());
        write_detection_file(&p, &doc).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(text.matches("\"role\"").count(), 1, "{text}");
        let back = read_detection_file(&p).unwrap();
        assert_eq!(back, doc);
        assert_eq!(back.detections[0].role(), None);
        assert_eq!(back.detections[1].role(), Some(crate::state::Role::Other));
        std::fs::write(
            &p,
            r#"{"image": "a.jpg", "width": 4, "height": 3, "detections": [
                {"x": 0, "y": 0, "w": 1, "h": 1, "score": 1, "role": "coach"}]}"#,
        )
        .unwrap();
        let e = read_detection_file(&p).unwrap_err().to_string();
        assert!(
            e.contains("000002.json") && e.contains("detections[0].role"),
            "{e}"
        );
    }

    #[test]
    fn bad_detection_files_name_file_and_field() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.json");
        let check = |text: &str, expect: &str| {
            std::fs::write(&p, text).unwrap();
            let e = read_detection_file(&p).unwrap_err().to_string();
            assert!(e.contains("bad.json") && e.contains(expect), "{e}");
        };
        check(
            r#"{"image": "a.jpg", "width": 4, "height": 3, "detections": [{"x": 0, "y": 0, "w": 1, "h": "1", "score": 1}]}"#,
            "detections[0].h",
        );
        check(
            r#"{"image": "a.jpg", "width": 4, "height": 3, "detections": [{"x": 0, "y": 0, "w": -1, "h": 1, "score": 1}]}"#,
            "detections[0].w",
        );
        check(
            r#"{"image": "a.jpg", "width": 4, "height": 3, "detections": [{"x": 0, "y": 0, "w": 1, "h": 1}]}"#,
            "score",
        );
        check(r#"{"image": "a.jpg", "width": 4"#, "EOF");
        check(
            r#"{"image": "a.jpg", "width": 0, "height": 3, "detections": []}"#,
            "width",
        );
        let missing = dir.path().join("none.json");
        let e = read_detection_file(&missing).unwrap_err().to_string();
        assert!(e.contains("none.json"), "{e}");
    }

    #[test]
    fn yolo_labels_are_denormalised() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("000001.txt");
        std::fs::write(&p, "2 0.5 0.5 0.1 0.2\n\n0 0.25 0.75 0.05 0.1\n").unwrap();
        let b = read_yolo_labels(&p, 1000, 500).unwrap();
        assert_eq!(b.len(), 2);
        assert_eq!(b[0].class, 2);
        let bx = b[0].image_box;
        assert!((bx.x_px - 450.0).abs() < 1e-9 && (bx.y_px - 200.0).abs() < 1e-9);
        assert!((bx.w_px - 100.0).abs() < 1e-9 && (bx.h_px - 100.0).abs() < 1e-9);
        assert_eq!(b[1].class, 0);
    }

    #[test]
    fn bad_yolo_lines_name_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.txt");
        for (text, expect) in [
            ("1 0.5 0.5 0.1 0.1\n1 0.5 0.5 0.1\n", "line 2"),
            ("a 0.5 0.5 0.1 0.1\n", "class"),
            ("1 0.5 nan 0.1 0.1\n", "cy"),
            ("1 0.5 0.5 -0.1 0.1\n", "negative"),
            ("-1 0.5 0.5 0.1 0.1\n", "line 1"),
        ] {
            std::fs::write(&p, text).unwrap();
            let e = read_yolo_labels(&p, 10, 10).unwrap_err().to_string();
            assert!(e.contains("x.txt") && e.contains(expect), "{text:?}: {e}");
        }
    }
}
