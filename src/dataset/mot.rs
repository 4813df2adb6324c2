//! SoccerNet-Tracking (MOT-format) sequences: `img1/`, `gt/gt.txt` with rows
//! `frame,id,x,y,w,h,conf,-1,-1,-1`, `gameinfo.ini` (one `trackletID_N= <class>;<detail>` line per
//! ground-truth id, e.g. `player team left;10`, `goalkeepers team right;1`, `referee;main`,
//! `ball;1`) and `seqinfo.ini` (`frameRate`, `seqLength`, `imWidth`, ...), and MOT-format
//! prediction files (the same rows, one per athlete and frame).
//!
//! A MOT sequence is read into the [`Labels`] of a SoccerNet-GSR sequence with image boxes only
//! (no pitch positions, no cameras), so the image-space evaluator scores it unchanged. Frames
//! are keyed by their frame number: ground truth past the last frame present in `img1/` is cut.

use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::image_id::{legacy_frame_index, ImageId, Split};
use super::json::{read_bytes, write_atomic};
use super::labels::{ImageInfo, Labels, SequenceInfo};
use super::predictions::Predictions;
use super::records::{BboxImage, JsonScalar, PersonRecord, RecordAttributes};
use super::DatasetError;
use crate::state::{GameState, JerseyNumber, Role, Team};

/// The ground-truth file of a MOT sequence, relative to the sequence folder.
pub const MOT_GT_FILE: &str = "gt/gt.txt";
/// The identity file of a SoccerNet-Tracking sequence.
pub const GAMEINFO_FILE: &str = "gameinfo.ini";
/// The metadata file of a MOT sequence.
pub const SEQINFO_FILE: &str = "seqinfo.ini";

/// Sequence number used in the image ids of a MOT sequence read as [`Labels`] (any fixed number
/// works: MOT frames are matched by frame number).
pub const MOT_SEQUENCE_NUMBER: u32 = 1;

/// Whether `dir` is a MOT-format sequence: it has `gt/gt.txt`.
pub fn is_mot_sequence(dir: &Path) -> bool {
    dir.join(MOT_GT_FILE).is_file()
}

/// Who a ground-truth id of `gameinfo.ini` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MotIdentity {
    pub role: Role,
    pub team: Option<Team>,
    /// The shirt number; `None` where the detail is a letter (`X`: not readable).
    pub jersey: Option<JerseyNumber>,
}

/// Parses the value of a `trackletID_N` line: `<class>;<detail>`, where the class is
/// `player|goalkeeper|goalkeepers [team left|right]`, `referee`, `ball`, `other` (also `staff`,
/// `coach`, `unknown`), and the detail of a player or goalkeeper is its number or a letter.
pub fn parse_tracklet_class(value: &str) -> Result<MotIdentity, String> {
    let (class, detail) = match value.split_once(';') {
        Some((c, d)) => (c.trim(), d.trim()),
        None => (value.trim(), ""),
    };
    let words: Vec<String> = class
        .split_whitespace()
        .map(|w| w.to_ascii_lowercase())
        .collect();
    let Some(first) = words.first() else {
        return Err("empty class".into());
    };
    let role = match first.as_str() {
        "player" | "players" => Role::Player,
        "goalkeeper" | "goalkeepers" => Role::Goalkeeper,
        "referee" | "referees" => Role::Referee,
        "ball" => Role::Ball,
        "other" | "others" | "staff" | "coach" | "unknown" => Role::Other,
        w => {
            return Err(format!(
                "unknown class {w:?} (expected player, goalkeeper, referee, ball or other)"
            ))
        }
    };
    let team = match words.iter().position(|w| w == "team") {
        Some(i) => match words.get(i + 1).map(String::as_str) {
            Some("left") => Some(Team::Left),
            Some("right") => Some(Team::Right),
            other => return Err(format!("team must be left or right, got {other:?}")),
        },
        None => None,
    };
    let team = team.filter(|_| matches!(role, Role::Player | Role::Goalkeeper));
    let jersey = if matches!(role, Role::Player | Role::Goalkeeper)
        && !detail.is_empty()
        && detail.bytes().all(|b| b.is_ascii_digit())
    {
        Some(
            detail
                .parse::<u16>()
                .ok()
                .and_then(|n| JerseyNumber::new(n).ok())
                .ok_or_else(|| format!("jersey number {detail:?} out of range"))?,
        )
    } else {
        None
    };
    Ok(MotIdentity { role, team, jersey })
}

/// A whole text file, naming it when it cannot be read or is not UTF-8.
fn read_text(file: &Path) -> Result<String, DatasetError> {
    String::from_utf8(read_bytes(file)?)
        .map_err(|e| DatasetError::invalid(file, "(document)", format!("not UTF-8: {e}")))
}

/// `key=value` lines of an ini file (section headers, blank lines and `;`/`#` comments
/// skipped), with their 1-based line numbers.
fn ini_entries(file: &Path) -> Result<Vec<(usize, String, String)>, DatasetError> {
    let text = read_text(file)?;
    ini_text_entries(file, &text)
}

fn ini_text_entries(file: &Path, text: &str) -> Result<Vec<(usize, String, String)>, DatasetError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with('[')
            || line.starts_with(';')
            || line.starts_with('#')
        {
            continue;
        }
        let Some((k, v)) = line.split_once('=') else {
            return Err(DatasetError::invalid(
                file,
                format!("line {}", i + 1),
                format!("expected key=value, got {line:?}"),
            ));
        };
        out.push((i + 1, k.trim().to_string(), v.trim().to_string()));
    }
    Ok(out)
}

/// Reads the identities of a `gameinfo.ini`: ground-truth id -> who it is. Errors name the file,
/// the line and the key.
pub fn read_gameinfo(file: &Path) -> Result<BTreeMap<u64, MotIdentity>, DatasetError> {
    let text = read_text(file)?;
    parse_gameinfo(file, &text)
}

/// The identities of the text of a `gameinfo.ini`; `file` names it in errors.
pub fn parse_gameinfo(file: &Path, text: &str) -> Result<BTreeMap<u64, MotIdentity>, DatasetError> {
    let mut ids = BTreeMap::new();
    for (line, key, value) in ini_text_entries(file, text)? {
        let Some(n) = key.strip_prefix("trackletID_") else {
            continue;
        };
        let at = format!("line {line} ({key})");
        let id: u64 = n.parse().map_err(|_| {
            DatasetError::invalid(file, &at, format!("{n:?} is not a non-negative integer id"))
        })?;
        let who = parse_tracklet_class(&value).map_err(|e| DatasetError::invalid(file, &at, e))?;
        if ids.insert(id, who).is_some() {
            return Err(DatasetError::invalid(
                file,
                at,
                format!("tracklet id {id} listed twice"),
            ));
        }
    }
    Ok(ids)
}

/// The fields of a `seqinfo.ini` the reader uses; every one optional.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SeqInfo {
    pub name: Option<String>,
    pub im_dir: Option<String>,
    pub frame_rate: Option<f64>,
    pub seq_length: Option<u32>,
    pub width_px: Option<u32>,
    pub height_px: Option<u32>,
    pub im_ext: Option<String>,
}

/// Reads a `seqinfo.ini`; numbers that do not parse are errors naming the key.
pub fn read_seqinfo(file: &Path) -> Result<SeqInfo, DatasetError> {
    let mut s = SeqInfo::default();
    for (line, key, value) in ini_entries(file)? {
        let at = || format!("line {line} ({key})");
        let int = |v: &str| -> Result<u32, DatasetError> {
            v.parse()
                .map_err(|_| DatasetError::invalid(file, at(), format!("{v:?} is not an integer")))
        };
        match key.as_str() {
            "name" => s.name = Some(value),
            "imDir" => s.im_dir = Some(value),
            "imExt" => s.im_ext = Some(value),
            "frameRate" => {
                let r: f64 = value
                    .parse()
                    .ok()
                    .filter(|r: &f64| *r > 0.0 && r.is_finite())
                    .ok_or_else(|| {
                        DatasetError::invalid(
                            file,
                            at(),
                            format!("{value:?} is not a positive rate"),
                        )
                    })?;
                s.frame_rate = Some(r);
            }
            "seqLength" => s.seq_length = Some(int(&value)?),
            "imWidth" => s.width_px = Some(int(&value)?),
            "imHeight" => s.height_px = Some(int(&value)?),
            _ => {}
        }
    }
    Ok(s)
}

/// One row of a MOT file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotRow {
    /// 1-based frame number.
    pub frame: u32,
    pub id: u64,
    pub bbox: BboxImage,
    /// The 7th column (1 in ground truth; the detection confidence in predictions).
    pub conf: f64,
}

/// A number of a MOT row that may be written as an integer or with a fraction ("3" or "3.0").
fn integral(field: &str) -> Option<u64> {
    let v: f64 = field.trim().parse().ok()?;
    (v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 1e15).then_some(v as u64)
}

/// Reads the rows of a MOT file (ground truth or predictions). At least six comma-separated
/// columns; frame >= 1 and id >= 0 integers, a finite box with positive width and height, each
/// (frame, id) once. Errors name the file, the line and the column.
pub fn read_mot_rows(file: &Path) -> Result<Vec<MotRow>, DatasetError> {
    let text = read_text(file)?;
    let mut rows = Vec::new();
    let mut seen = HashSet::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let at = |col: &str| format!("line {} ({col})", i + 1);
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() < 6 {
            return Err(DatasetError::invalid(
                file,
                at("row"),
                format!(
                    "{} columns; expected frame,id,x,y,w,h[,conf,...]",
                    cols.len()
                ),
            ));
        }
        let frame = integral(cols[0])
            .filter(|&f| (1..=999_999).contains(&f))
            .ok_or_else(|| {
                DatasetError::invalid(
                    file,
                    at("frame"),
                    format!("{:?} is not a frame number in 1..=999999", cols[0]),
                )
            })? as u32;
        let id = integral(cols[1]).ok_or_else(|| {
            DatasetError::invalid(
                file,
                at("id"),
                format!("{:?} is not a non-negative integer", cols[1]),
            )
        })?;
        let mut v = [0.0f64; 4];
        for (k, name) in ["x", "y", "w", "h"].iter().enumerate() {
            v[k] = cols[2 + k]
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    DatasetError::invalid(
                        file,
                        at(name),
                        format!("{:?} is not a finite number", cols[2 + k]),
                    )
                })?;
        }
        if v[2] <= 0.0 || v[3] <= 0.0 {
            return Err(DatasetError::invalid(
                file,
                at("w,h"),
                format!("box {}x{} has no area", v[2], v[3]),
            ));
        }
        let conf = match cols.get(6) {
            Some(c) => c
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    DatasetError::invalid(file, at("conf"), format!("{c:?} is not a finite number"))
                })?,
            None => 1.0,
        };
        if !seen.insert((frame, id)) {
            return Err(DatasetError::invalid(
                file,
                at("id"),
                format!("id {id} appears twice in frame {frame}"),
            ));
        }
        rows.push(MotRow {
            frame,
            id,
            bbox: BboxImage {
                x: v[0],
                y: v[1],
                w: v[2],
                h: v[3],
                x_center: Some(v[0] + v[2] / 2.0),
                y_center: Some(v[1] + v[3] / 2.0),
            },
            conf,
        });
    }
    Ok(rows)
}

/// Every athlete of a game state with an image box, with its frame number and box, in every
/// frame (also frames without a camera), the ball left out.
fn athlete_boxes(
    state: &GameState,
) -> impl Iterator<Item = (u32, &crate::state::AthleteState, &crate::geom::ImageBox)> {
    state.frames.iter().flat_map(|f| {
        f.athletes
            .iter()
            .filter(|a| a.attributes.role != Role::Ball)
            .filter_map(move |a| a.image_box.as_ref().map(|b| (f.frame, a, b)))
    })
}

/// The MOT rows of a game state: every athlete with an image box, in every frame (also frames
/// without a camera, which the SoccerNet-GSR file must leave out), the ball left out.
pub fn mot_rows(state: &GameState) -> Vec<MotRow> {
    athlete_boxes(state)
        .map(|(frame, a, b)| MotRow {
            frame,
            id: a.track_id,
            bbox: BboxImage::from_box(b),
            conf: a.confidence.unwrap_or(1.0),
        })
        .collect()
}

/// Writes MOT rows atomically as `frame,id,x,y,w,h,conf,-1,-1,-1`.
pub fn write_mot(file: &Path, rows: &[MotRow]) -> Result<(), DatasetError> {
    let mut text = String::with_capacity(rows.len() * 48);
    for r in rows {
        let b = &r.bbox;
        let _ = writeln!(
            text,
            "{},{},{:.2},{:.2},{:.2},{:.2},{:.4},-1,-1,-1",
            r.frame, r.id, b.x, b.y, b.w, b.h, r.conf
        );
    }
    write_atomic(file, text.as_bytes())
}

fn mot_record(
    image_id: String,
    id: u64,
    who: MotIdentity,
    bbox: BboxImage,
    conf: Option<f64>,
) -> PersonRecord {
    PersonRecord {
        id: None,
        image_id,
        track_id: id,
        supercategory: "object".into(),
        category_id: JsonScalar::from(who.role.category_id()),
        attributes: RecordAttributes {
            role: who.role,
            team: who.team,
            jersey: who.jersey,
        },
        bbox_image: Some(bbox),
        bbox_pitch: None,
        confidence: conf,
    }
}

/// The image id a MOT frame gets in [`Labels`] and [`Predictions`] read from MOT files.
pub fn mot_image_id(split: Split, frame: u32) -> String {
    ImageId::new(split, MOT_SEQUENCE_NUMBER, frame).to_string()
}

/// The athletes of a game state as predictions keyed like a MOT sequence's frames (image ids
/// of [`mot_image_id`]): image boxes with role, team and number, on every frame with an image
/// box (also frames without a camera), the ball left out; for identification figures against
/// a MOT sequence with a `gameinfo.ini`.
pub fn mot_identified_predictions(state: &GameState, split: Split) -> Predictions {
    let records = athlete_boxes(state)
        .map(|(frame, a, b)| {
            let who = MotIdentity {
                role: a.attributes.role,
                team: a.attributes.team,
                jersey: a.attributes.jersey,
            };
            mot_record(
                mot_image_id(split, frame),
                a.track_id,
                who,
                BboxImage::from_box(b),
                a.confidence,
            )
        })
        .collect();
    Predictions {
        records,
        skipped_non_object: 0,
    }
}

/// Predictions read from MOT rows: image boxes only, every row an athlete (role player).
pub fn mot_predictions(rows: &[MotRow], split: Split) -> Predictions {
    let who = MotIdentity {
        role: Role::Player,
        team: None,
        jersey: None,
    };
    Predictions {
        records: rows
            .iter()
            .map(|r| {
                mot_record(
                    mot_image_id(split, r.frame),
                    r.id,
                    who,
                    r.bbox,
                    Some(r.conf),
                )
            })
            .collect(),
        skipped_non_object: 0,
    }
}

/// A MOT sequence read as SoccerNet-GSR ground truth.
#[derive(Debug, Clone)]
pub struct MotSequence {
    pub labels: Labels,
    /// The identity file used, if any (without one every id is an athlete of unknown role).
    pub gameinfo: Option<PathBuf>,
    /// Ground-truth rows left out because their frame is not in `img1/`.
    pub rows_cut: usize,
    /// Ground-truth ids the identity file does not list (read as athletes of unknown role; all
    /// of them when there is no identity file).
    pub ids_without_identity: Vec<u64>,
}

/// Frame numbers of the images in `dir`: the number in each file stem (`000006.jpg` is 6).
fn present_frames(dir: &Path) -> Result<BTreeMap<u32, String>, DatasetError> {
    let mut out = BTreeMap::new();
    for f in super::frames::list_frames(dir)? {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let stem = f
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let Some(n) = stem
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=999_999).contains(n))
        else {
            return Err(DatasetError::Layout {
                dir: dir.to_path_buf(),
                reason: format!(
                    "frame file {name:?} is not named by its frame number (000001.jpg)"
                ),
            });
        };
        out.insert(n, name);
    }
    Ok(out)
}

/// Reads a MOT sequence folder: `gt/gt.txt`, the identities of `gameinfo` (default
/// `<dir>/gameinfo.ini` where it exists), `seqinfo.ini` where it exists, and the frames of
/// `img1/` (or of `seqLength`, or of the ground truth, when there is no `img1/`). An id the
/// identity file does not list is an athlete of unknown role, team and number (counted in
/// [`MotSequence::ids_without_identity`]); the ball must be listed to be left out of scoring.
pub fn read_mot_sequence(
    dir: &Path,
    gameinfo: Option<&Path>,
    split: Split,
) -> Result<MotSequence, DatasetError> {
    let gameinfo_file = match gameinfo {
        Some(f) => Some(f.to_path_buf()),
        None => Some(dir.join(GAMEINFO_FILE)).filter(|f| f.is_file()),
    };
    let identities = match gameinfo_file {
        Some(f) => {
            let ids = read_gameinfo(&f)?;
            Some((f, ids))
        }
        None => None,
    };
    mot_sequence_with(dir, identities, split)
}

/// [`read_mot_sequence`] with the identities given (and the file they came from).
pub fn mot_sequence_with(
    dir: &Path,
    identities: Option<(PathBuf, BTreeMap<u64, MotIdentity>)>,
    split: Split,
) -> Result<MotSequence, DatasetError> {
    let (gameinfo_file, identities) = match identities {
        Some((f, ids)) => (Some(f), Some(ids)),
        None => (None, None),
    };
    let gt_file = dir.join(MOT_GT_FILE);
    let rows = read_mot_rows(&gt_file)?;
    let seqinfo_file = dir.join(SEQINFO_FILE);
    let seqinfo = if seqinfo_file.is_file() {
        read_seqinfo(&seqinfo_file)?
    } else {
        SeqInfo::default()
    };
    let im_dir = seqinfo.im_dir.clone().unwrap_or_else(|| "img1".into());
    let frames_dir = dir.join(&im_dir);
    let frames: BTreeMap<u32, String> = if frames_dir.is_dir() {
        present_frames(&frames_dir)?
    } else {
        let last = seqinfo
            .seq_length
            .unwrap_or_else(|| rows.iter().map(|r| r.frame).max().unwrap_or(0));
        (1..=last).map(|n| (n, format!("{n:06}.jpg"))).collect()
    };
    if frames.is_empty() {
        return Err(DatasetError::Layout {
            dir: dir.to_path_buf(),
            reason: "no frames".into(),
        });
    }
    let mut persons = Vec::with_capacity(rows.len());
    let mut rows_cut = 0;
    let athlete = MotIdentity {
        role: Role::Player,
        team: None,
        jersey: None,
    };
    let mut unlisted = std::collections::BTreeSet::new();
    for r in &rows {
        let who = match identities.as_ref().and_then(|ids| ids.get(&r.id)) {
            Some(w) => *w,
            None => {
                unlisted.insert(r.id);
                athlete
            }
        };
        if !frames.contains_key(&r.frame) {
            rows_cut += 1;
            continue;
        }
        persons.push(mot_record(
            mot_image_id(split, r.frame),
            r.id,
            who,
            r.bbox,
            None,
        ));
    }
    let name = seqinfo.name.clone().unwrap_or_else(|| {
        dir.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let images = frames
        .iter()
        .map(|(&n, file)| ImageInfo {
            image_id: mot_image_id(split, n),
            file_name: file.clone(),
            width: seqinfo.width_px.unwrap_or(0),
            height: seqinfo.height_px.unwrap_or(0),
            is_labeled: true,
            has_labeled_person: true,
            has_labeled_pitch: true,
            has_labeled_camera: true,
            ignore_regions_x: Vec::new(),
            ignore_regions_y: Vec::new(),
        })
        .collect::<Vec<_>>();
    let labels = Labels {
        info: SequenceInfo {
            name,
            im_dir,
            frame_rate: seqinfo.frame_rate.unwrap_or(25.0),
            seq_length: images.len() as u32,
            im_ext: seqinfo.im_ext.clone().unwrap_or_else(|| ".jpg".into()),
            version: None,
        },
        images,
        categories: Labels::standard_categories(),
        persons,
        pitches: Vec::new(),
        cameras: Vec::new(),
    };
    Ok(MotSequence {
        labels,
        gameinfo: gameinfo_file,
        rows_cut,
        ids_without_identity: unlisted.into_iter().collect(),
    })
}

/// Prediction records re-keyed to [`mot_image_id`] by their frame number (a JSON scored
/// against a MOT sequence): a 10-digit image id by its frame, another id as the official
/// evaluator reads it (its last 4 characters a 0-based frame index); ids that are neither are
/// kept as they are (and so not scored).
pub fn rekey_to_mot_frames(preds: &mut Predictions, split: Split) {
    for r in &mut preds.records {
        if let Some(id) = ImageId::parse(&r.image_id) {
            r.image_id = mot_image_id(split, id.frame);
            continue;
        }
        if let Some(index) = legacy_frame_index(&r.image_id).filter(|&i| i < 999_999) {
            r.image_id = mot_image_id(split, index as u32 + 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("gsr-mot-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn tracklet_classes_of_soccernet_tracking() {
        let p = parse_tracklet_class("player team left;10").unwrap();
        assert_eq!(
            (p.role, p.team, p.jersey.map(|j| j.value())),
            (Role::Player, Some(Team::Left), Some(10))
        );
        let g = parse_tracklet_class(" goalkeepers team right;1").unwrap();
        assert_eq!((g.role, g.team), (Role::Goalkeeper, Some(Team::Right)));
        let x = parse_tracklet_class("player team right;X").unwrap();
        assert_eq!((x.team, x.jersey), (Some(Team::Right), None));
        let r = parse_tracklet_class("referee;main").unwrap();
        assert_eq!((r.role, r.team, r.jersey), (Role::Referee, None, None));
        assert_eq!(parse_tracklet_class("ball;1").unwrap().role, Role::Ball);
        assert_eq!(
            parse_tracklet_class("other;staff").unwrap().role,
            Role::Other
        );
        assert!(parse_tracklet_class("dog;1").unwrap_err().contains("dog"));
        assert!(parse_tracklet_class("player team middle;3").is_err());
        assert!(parse_tracklet_class("player team left;99999").is_err());
    }

    #[test]
    fn rows_round_trip_and_bad_rows_name_line_and_column() {
        let d = tmp("rows");
        let f = d.join("p.txt");
        let state = GameState::from_observations([(
            3,
            crate::state::AthleteState {
                track_id: 7,
                attributes: crate::state::Attributes::new(Role::Player, None, None),
                pitch: None,
                image_box: Some(crate::geom::ImageBox::new(10.0, 20.0, 30.0, 80.0)),
                confidence: Some(0.5),
            },
        )]);
        let rows = mot_rows(&state);
        write_mot(&f, &rows).unwrap();
        let back = read_mot_rows(&f).unwrap();
        assert_eq!(back.len(), 1);
        assert_eq!((back[0].frame, back[0].id), (3, 7));
        assert!((back[0].bbox.w - rows[0].bbox.w).abs() < 0.01);
        for (text, want) in [
            ("1,2,3,4,5\n", "line 1 (row)"),
            ("1,2,3,4,5,6\n0,2,3,4,5,6\n", "line 2 (frame)"),
            ("1,-2,3,4,5,6\n", "line 1 (id)"),
            ("1,2,3,nan,5,6\n", "line 1 (y)"),
            ("1,2,3,4,0,6\n", "line 1 (w,h)"),
            ("1,2,3,4,5,6\n1,2,3,4,5,6\n", "line 2 (id)"),
        ] {
            std::fs::write(&f, text).unwrap();
            let e = read_mot_rows(&f).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("p.txt"), "{text:?}: {e}");
        }
        std::fs::write(&f, "1.0,2.0,3,4,5,6,0.9,-1,-1,-1\n").unwrap();
        assert_eq!(read_mot_rows(&f).unwrap()[0].id, 2);
    }

    #[test]
    fn a_sequence_is_cut_to_its_frames_and_takes_its_identities() {
        let d = tmp("seq");
        std::fs::create_dir_all(d.join("gt")).unwrap();
        std::fs::create_dir_all(d.join("img1")).unwrap();
        for n in [1, 2, 4] {
            std::fs::write(d.join(format!("img1/{n:06}.jpg")), b"").unwrap();
        }
        std::fs::write(
            d.join("gt/gt.txt"),
            "1,1,0,0,10,30,1,-1,-1,-1\n2,1,1,0,10,30,1,-1,-1,-1\n3,1,2,0,10,30,1,-1,-1,-1\n1,5,50,50,4,4,1,-1,-1,-1\n9,5,50,50,4,4,1,-1,-1,-1\n",
        )
        .unwrap();
        std::fs::write(
            d.join("gameinfo.ini"),
            "[Sequence]\nname=SNMOT-X\nnum_tracklets=2\ntrackletID_1= player team left;7\ntrackletID_5= ball;1\n",
        )
        .unwrap();
        let s = read_mot_sequence(&d, None, Split::Valid).unwrap();
        assert_eq!(s.rows_cut, 2, "frames 3 and 9 are not in img1");
        assert_eq!(s.labels.images.len(), 3);
        assert_eq!(s.labels.persons.len(), 3);
        assert!(s
            .labels
            .images
            .iter()
            .any(|i| i.image_id == mot_image_id(Split::Valid, 4)));
        let ball = s.labels.persons.iter().find(|p| p.track_id == 5).unwrap();
        assert_eq!(ball.attributes.role, Role::Ball);
        let p = s.labels.persons.iter().find(|p| p.track_id == 1).unwrap();
        assert_eq!(p.attributes.jersey.map(|j| j.value()), Some(7));
        assert!(s.ids_without_identity.is_empty());
        // An id the identity file does not list is an athlete of unknown identity, counted.
        std::fs::write(d.join("gameinfo.ini"), "trackletID_1= player team left;7\n").unwrap();
        let s = read_mot_sequence(&d, None, Split::Valid).unwrap();
        assert_eq!(s.ids_without_identity, vec![5]);
        let five = s.labels.persons.iter().find(|p| p.track_id == 5).unwrap();
        assert_eq!(five.attributes.role, Role::Player);
        // A malformed identity line names the file and the key.
        std::fs::write(d.join("gameinfo.ini"), "trackletID_1= keeper;7\n").unwrap();
        let e = read_mot_sequence(&d, None, Split::Valid)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("gameinfo.ini") && e.contains("trackletID_1"),
            "{e}"
        );
        // Without an identity file every id is an athlete.
        std::fs::remove_file(d.join("gameinfo.ini")).unwrap();
        let s = read_mot_sequence(&d, None, Split::Valid).unwrap();
        assert!(s.gameinfo.is_none());
        assert_eq!(s.ids_without_identity, vec![1, 5]);
        assert!(s
            .labels
            .persons
            .iter()
            .all(|p| p.attributes.role == Role::Player));
    }
}
