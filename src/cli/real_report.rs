//! `gsr real-report`: every calibration figure on the real material of `../shared/realdata`
//! (layout in its README), printed as text and written as JSON with stable keys, and checked
//! against floors so that a change that hurts real footage fails CI.
//!
//! Sources and what is measured:
//! - `dfl/keypoints` (277 frames, fitted homographies) and `dfl/boxes` (224 frames, athlete
//!   boxes): share calibrated, ground error over the visible pitch (mean per frame; median and
//!   p90 over calibrated frames), share within 1.5 m, the refusal rule's quality, the share of
//!   labelled feet on the pitch; the reprojection error of the labelled keypoints that lie on
//!   markings, through the camera found and through the fitted homography (a figure that does
//!   not rest on the approximate homographies); per match, on the tuning matches and on the others apart;
//!   each with `--display-aspect 16:9` (`flag`) and with the aspect detected (`auto`).
//! - `wc14/16.jpg` (exact homography): mean ground error.
//! - `broadcast/` (7 frames): calibrated, reprojection error of hand-labelled keypoints
//!   (`data/broadcast_keypoints.json`).
//! - `sequences/snmot060` (300-frame clip, MOT boxes): cameras per frame (fitted, filled),
//!   frame-to-frame jitter of projected image points, speed of the projected feet.
//! - `video/*.mp4` (through ffmpeg), `sequences/lei_liv_512`, `sequences/ind_tha`: share
//!   calibrated and jitter.
//! - `sn22_lines`, `wc14/test_lines`: accuracy@5 of the line solver, labelled and unlabelled.
//! - `detection`: athlete detection precision, recall and F1 at IoU 0.5 on `dfl/boxes` (per
//!   split and match, people beyond the lines left out as the labels leave them out) and on
//!   SNMOT-060 (as one clip, against `gt.txt`), with the recall of athletes in crowds (boxes
//!   overlapping another labelled box); and the roles of the matched `dfl/boxes` boxes, each
//!   frame read as a still (accuracy, goalkeeper, referee and player recall).
//! - `tracking`: SNMOT-060 through the whole pipeline, scored in image space against
//!   `gt.txt` with the identities of `tests/data/snmot060/gameinfo.ini`: HOTA, MOTA, IDF1,
//!   predicted tracks per true track; and the same run's team, role and jersey figures against
//!   those identities (our labels, `gsr::eval::attributes`).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use nalgebra::{Matrix3, Vector3};
use serde_json::json;

use super::Failure;
use gsr::calib::{CalibParams, FrameStatus};
use gsr::dataset::{
    list_frames, mot_identified_predictions, mot_predictions, mot_rows, mot_sequence_with,
    parse_gameinfo, read_yolo_labels, write_atomic, ImageId, MotSequence, Split,
};
use gsr::detect::DetectParams;
use gsr::eval::attributes::attribute_counts;
use gsr::eval::detection::{
    match_image, DetectionBox, DetectionCounts, RoleCounts, DEFAULT_IOU_THRESHOLD,
};
use gsr::eval::hota::mean;
use gsr::eval::{score_sequence, EvalParams, EvalSpace};
use gsr::geom::ImageBox;
use gsr::geom::{Camera, WorldPoint};
use gsr::identify::IdentifyParams;
use gsr::pipeline::calibration::{
    calibrate_clip_files, calibrate_files, CalibratedFrame, FrameOptions,
};
use gsr::pipeline::detection::{detect_and_observe_files, detect_files};
use gsr::pipeline::identification::identify_frame;

use super::eval_det::yolo_role;
use gsr::pipeline::run::{run_clip, RunParams};
use gsr::state::{GameState, Role};

/// The DFL matches the calibration was tuned on; every other match is reported apart.
pub const TUNE_MATCHES: [&str; 4] = ["08fd33", "121364", "2e57b9", "42ba34"];

/// Hand-labelled keypoints of the `broadcast/` frames (our own annotations).
const BROADCAST_KEYPOINTS: &str = include_str!("../../data/broadcast_keypoints.json");

#[derive(Args, Debug)]
pub struct RealReportArgs {
    /// The real material (the `../shared/realdata` layout).
    #[arg(long, default_value = "../shared/realdata")]
    data: PathBuf,
    /// Write the figures to this JSON file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Check the figures against floors: a JSON object {"figure key": {"min": v} or
    /// {"max": v}}; exit 1 listing every figure beyond its floor.
    #[arg(long)]
    floors: Option<PathBuf>,
    /// Only these sections (dfl-keypoints, dfl-boxes, wc14, broadcast, snmot060, video,
    /// sequences, lines, detection, tracking); all by default.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// At most this many frames per DFL set (a quick look; figures then differ).
    #[arg(long)]
    limit: Option<usize>,
    /// Commit the figures were made on, written into the JSON (default: `git rev-parse HEAD`
    /// of the current folder, when there is one).
    #[arg(long)]
    commit: Option<String>,
}

/// The figures, by stable key.
#[derive(Default)]
struct Figures(BTreeMap<String, f64>);

impl Figures {
    fn set(&mut self, key: impl Into<String>, v: f64) {
        self.0.insert(key.into(), v);
    }
}

fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Input(e.into())
}

fn read_json(path: &Path) -> Result<serde_json::Value, Failure> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("{}: cannot read", path.display()))
        .map_err(Failure::Input)?;
    serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: invalid JSON", path.display()))
        .map_err(Failure::Input)
}

fn matrix(v: &serde_json::Value, file: &Path, field: &str) -> Result<Matrix3<f64>, Failure> {
    let bad = || {
        Failure::Input(anyhow::anyhow!(
            "{}: {field} must be a 3x3 array of numbers",
            file.display()
        ))
    };
    let rows = v.get(field).and_then(|r| r.as_array()).ok_or_else(bad)?;
    if rows.len() != 3 {
        return Err(bad());
    }
    let mut m = Matrix3::zeros();
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array().filter(|r| r.len() == 3).ok_or_else(bad)?;
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
        }
    }
    Ok(m)
}

fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let pos = q * (s.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    s[lo] + (pos - lo as f64) * (s[hi] - s[lo])
}

/// Mean ground error (m) of `cam` (for the stored pixels of a `sw` x `sh` image) over the
/// pitch points every metre whose true image (homography `h`, SoccerNet metres -> pixels of a
/// `tw` x `th` frame) is inside the frame. Points the camera cannot map count as 100 m.
fn ground_error(cam: &Camera, h: &Matrix3<f64>, tw: f64, th: f64, sw: f64, sh: f64) -> f64 {
    let h = if (h * Vector3::new(0.0, 0.0, 1.0)).z < 0.0 {
        -h
    } else {
        *h
    };
    let mut errs = Vec::new();
    for xi in -52..=52 {
        for yi in -34..=34 {
            let (x, y) = (xi as f64, yi as f64);
            let p = h * Vector3::new(x, y, 1.0);
            if p.z <= 0.0 {
                continue;
            }
            let (u, v) = (p.x / p.z, p.y / p.z);
            if !(0.0..tw).contains(&u) || !(0.0..th).contains(&v) {
                continue;
            }
            let e = cam
                .pixel_to_ground(u * sw / tw, v * sh / th)
                .map(|g| ((g.0 - x).powi(2) + (g.1 - y).powi(2)).sqrt().min(100.0))
                .unwrap_or(100.0);
            errs.push(e);
        }
    }
    if errs.is_empty() {
        return 100.0;
    }
    errs.iter().sum::<f64>() / errs.len() as f64
}

/// One frame with a known homography: its calibration outcome and errors.
struct KnownFrame {
    group: String,
    calibrated: bool,
    error_m: Option<f64>,
    refused_error_m: Option<f64>,
    /// Calibrated frames with labelled keypoints: the mean reprojection error (pixels of the
    /// 1920x1080 frame) of the well-defined visible keypoints through the camera found and
    /// through the fitted homography.
    keypoints_px: Option<KeypointErrors>,
}

/// Mean reprojection errors (px at 1920x1080) of one frame's labelled keypoints.
#[derive(Clone, Copy)]
struct KeypointErrors {
    camera_px: f64,
    homography_px: f64,
}

/// Pitch positions (SoccerNet metres) of the 32 keypoints of the DFL labels, in their order
/// (roboflow/sports `SoccerPitchConfiguration.vertices` on the 105x68 m model the
/// homographies were fitted to), `None` for the four that are no marking crossing (vertices
/// 11, 12, 19 and 20: the goal area's width carried onto a penalty-box line, placed by eye; the
/// dataset's note names them): the reprojection figure uses only points a labeller can place
/// on a marking.
const DFL_KEYPOINTS_M: [Option<[f64; 2]>; 32] = {
    const L: f64 = 52.5; // half length
    const W: f64 = 34.0; // half width
    const PB: f64 = 20.16; // half width of the penalty box
    const GB: f64 = 9.16; // half width of the goal area
    const R: f64 = 9.15; // centre circle
    [
        Some([-L, -W]),
        Some([-L, -PB]),
        Some([-L, -GB]),
        Some([-L, GB]),
        Some([-L, PB]),
        Some([-L, W]),
        Some([-L + 5.5, -GB]),
        Some([-L + 5.5, GB]),
        Some([-L + 11.0, 0.0]),
        Some([-L + 16.5, -PB]),
        None,
        None,
        Some([-L + 16.5, PB]),
        Some([0.0, -W]),
        Some([0.0, -R]),
        Some([0.0, R]),
        Some([0.0, W]),
        Some([L - 16.5, -PB]),
        None,
        None,
        Some([L - 16.5, PB]),
        Some([L - 11.0, 0.0]),
        Some([L - 5.5, -GB]),
        Some([L - 5.5, GB]),
        Some([L, -W]),
        Some([L, -PB]),
        Some([L, -GB]),
        Some([L, GB]),
        Some([L, PB]),
        Some([L, W]),
        Some([-R, 0.0]),
        Some([R, 0.0]),
    ]
};

/// The visible (v = 2) keypoints of a DFL YOLO-pose label (`class cx cy w h` then 32 times
/// `x y v`, normalised), as (vertex index, pixel of a `w` x `h` frame).
fn read_dfl_keypoints(path: &Path, w: f64, h: f64) -> Result<Vec<(usize, [f64; 2])>, Failure> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))
        .map_err(Failure::Input)?;
    let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let vals: Vec<f64> = line
        .split_whitespace()
        .enumerate()
        .map(|(i, s)| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Failure::Input(anyhow::anyhow!(
                        "{}: value {} ({s:?}) is not a number",
                        path.display(),
                        i + 1
                    ))
                })
        })
        .collect::<Result<_, _>>()?;
    if vals.len() != 5 + 3 * 32 {
        return Err(Failure::Input(anyhow::anyhow!(
            "{}: expected 101 values (class, box, 32 keypoints x y v), found {}",
            path.display(),
            vals.len()
        )));
    }
    Ok((0..32)
        .filter(|j| vals[7 + 3 * j] == 2.0)
        .map(|j| (j, [vals[5 + 3 * j] * w, vals[6 + 3 * j] * h]))
        .collect())
}

/// Reprojection errors of the well-defined keypoints of `kps` (pixels of a `tw` x `th`
/// frame) through `cam` (for a `sw` x `sh` image) and through the homography `h`; each point's
/// error is capped at 100 px. `None` when no well-defined keypoint is visible.
fn keypoint_errors(
    cam: &Camera,
    h: &Matrix3<f64>,
    kps: &[(usize, [f64; 2])],
    (tw, th): (f64, f64),
    (sw, sh): (f64, f64),
) -> Option<KeypointErrors> {
    let (mut cs, mut hs, mut n) = (0.0, 0.0, 0usize);
    for (j, px) in kps {
        let Some(Some(w)) = DFL_KEYPOINTS_M.get(*j) else {
            continue;
        };
        let dist = |q: Option<[f64; 2]>| {
            q.map_or(100.0, |q| {
                ((q[0] - px[0]).powi(2) + (q[1] - px[1]).powi(2))
                    .sqrt()
                    .min(100.0)
            })
        };
        let c = cam
            .project_in_view(WorldPoint::new(w[0], w[1], 0.0))
            .map(|p| [p.x_px * tw / sw, p.y_px * th / sh]);
        let p = h * Vector3::new(w[0], w[1], 1.0);
        let hp = (p.z.abs() > 1e-12).then(|| [p.x / p.z, p.y / p.z]);
        cs += dist(c);
        hs += dist(hp);
        n += 1;
    }
    (n > 0).then(|| KeypointErrors {
        camera_px: cs / n as f64,
        homography_px: hs / n as f64,
    })
}

/// Share figures of frames with a known homography under `prefix`.
fn known_figures(fig: &mut Figures, prefix: &str, frames: &[&KnownFrame]) {
    let n = frames.len().max(1) as f64;
    let cal: Vec<f64> = frames
        .iter()
        .filter(|f| f.calibrated)
        .filter_map(|f| f.error_m)
        .collect();
    let good = cal.iter().filter(|e| **e <= 1.5).count();
    let refused_good = frames
        .iter()
        .filter(|f| !f.calibrated && f.refused_error_m.is_some_and(|e| e <= 1.5))
        .count();
    fig.set(format!("{prefix}.frames"), frames.len() as f64);
    fig.set(format!("{prefix}.calibrated"), cal.len() as f64 / n);
    fig.set(format!("{prefix}.within_1_5m"), good as f64 / n);
    fig.set(format!("{prefix}.median_m"), quantile(&cal, 0.5));
    fig.set(format!("{prefix}.p90_m"), quantile(&cal, 0.9));
    fig.set(
        format!("{prefix}.accepted_within_1_5m"),
        good as f64 / cal.len().max(1) as f64,
    );
    fig.set(
        format!("{prefix}.good_refused"),
        refused_good as f64 / (good + refused_good).max(1) as f64,
    );
    let kp: Vec<KeypointErrors> = frames
        .iter()
        .filter(|f| f.calibrated)
        .filter_map(|f| f.keypoints_px)
        .collect();
    if !kp.is_empty() {
        let cam: Vec<f64> = kp.iter().map(|k| k.camera_px).collect();
        let hom: Vec<f64> = kp.iter().map(|k| k.homography_px).collect();
        fig.set(format!("{prefix}.keypoints_px_median"), quantile(&cam, 0.5));
        fig.set(
            format!("{prefix}.keypoints_homography_px_median"),
            quantile(&hom, 0.5),
        );
        fig.set(
            format!("{prefix}.keypoints_within_10px"),
            cam.iter().filter(|e| **e <= 10.0).count() as f64 / kp.len() as f64,
        );
    }
}

fn print_known(fig: &Figures, prefix: &str, label: &str) {
    let g = |k: &str| {
        fig.0
            .get(&format!("{prefix}.{k}"))
            .copied()
            .unwrap_or(f64::NAN)
    };
    println!(
        "  {label:<22} {:>4} frames  calibrated {:>5.1}%  within 1.5 m {:>5.1}%  median {:.2} m  p90 {:.2} m  accepted within 1.5 m {:>5.1}%  good refused {:>4.1}%",
        g("frames"),
        100.0 * g("calibrated"),
        100.0 * g("within_1_5m"),
        g("median_m"),
        g("p90_m"),
        100.0 * g("accepted_within_1_5m"),
        100.0 * g("good_refused"),
    );
    if fig.0.contains_key(&format!("{prefix}.keypoints_px_median")) {
        println!(
            "  {:<22} keypoints: camera median {:.2} px (fitted homography {:.2} px), camera within 10 px {:>5.1}%",
            "",
            g("keypoints_px_median"),
            g("keypoints_homography_px_median"),
            100.0 * g("keypoints_within_10px"),
        );
    }
}

/// The match of a DFL key `<match>_<clip>_<n>`.
fn dfl_match(key: &str) -> String {
    key.split('_').next().unwrap_or("").to_string()
}

fn is_tune(group: &str) -> bool {
    TUNE_MATCHES.contains(&group)
}

/// Figures per group (all, tune, held_out, each match).
fn group_figures(fig: &mut Figures, prefix: &str, frames: &[KnownFrame], label: &str) {
    let all: Vec<&KnownFrame> = frames.iter().collect();
    known_figures(fig, &format!("{prefix}.all"), &all);
    print_known(fig, &format!("{prefix}.all"), &format!("{label} all"));
    let tune: Vec<&KnownFrame> = frames.iter().filter(|f| is_tune(&f.group)).collect();
    known_figures(fig, &format!("{prefix}.tune"), &tune);
    print_known(fig, &format!("{prefix}.tune"), &format!("{label} tuning"));
    let held: Vec<&KnownFrame> = frames.iter().filter(|f| !is_tune(&f.group)).collect();
    known_figures(fig, &format!("{prefix}.held_out"), &held);
    print_known(
        fig,
        &format!("{prefix}.held_out"),
        &format!("{label} held out"),
    );
    let mut groups: Vec<&str> = frames.iter().map(|f| f.group.as_str()).collect();
    groups.sort();
    groups.dedup();
    for g in groups {
        let these: Vec<&KnownFrame> = frames.iter().filter(|f| f.group == g).collect();
        let key = format!("{prefix}.match.{g}");
        known_figures(fig, &key, &these);
        print_known(
            fig,
            &key,
            &format!("  {g}{}", if is_tune(g) { " (tune)" } else { "" }),
        );
    }
}

/// A split's figures: `emit(name, selects_group)`.
type SplitEmit<'e> = dyn FnMut(&str, &dyn Fn(&str) -> bool) + 'e;

/// Calls `emit(name, selects_group)` for the splits of the DFL rows: `all`, `tune`,
/// `held_out`, then `match.<group>` for every group of `groups`, sorted.
fn each_split<'a>(groups: impl Iterator<Item = &'a str>, emit: &mut SplitEmit) {
    emit("all", &|_| true);
    emit("tune", &|g| is_tune(g));
    emit("held_out", &|g| !is_tune(g));
    let mut groups: Vec<&str> = groups.collect();
    groups.sort_unstable();
    groups.dedup();
    for g in groups {
        emit(&format!("match.{g}"), &|x| x == g);
    }
}

/// Calibrates independent frames, with the aspect given or detected.
fn calibrate_independent(
    files: &[PathBuf],
    aspect: Option<f64>,
) -> Result<Vec<CalibratedFrame>, Failure> {
    calibrate_files(
        files,
        &CalibParams::default(),
        FrameOptions {
            display_aspect: aspect,
            independent: true,
        },
        &|_| {},
    )
    .map_err(input)
}

/// The DFL homographies: key -> (SoccerNet metres -> 1920x1080 pixels, paired-frame flag).
fn dfl_homographies(file: &Path) -> Result<BTreeMap<String, (Matrix3<f64>, bool)>, Failure> {
    let v = read_json(file)?;
    let frames = v
        .get("frames")
        .and_then(|f| f.as_object())
        .ok_or_else(|| input(anyhow::anyhow!("{}: no frames object", file.display())))?;
    // Corner origin, y towards the camera: x_sn = x - 52.5, y_sn = y - 34.
    let t = Matrix3::new(1.0, 0.0, 52.5, 0.0, 1.0, 34.0, 0.0, 0.0, 1.0);
    let mut out = BTreeMap::new();
    for (key, f) in frames {
        let h = matrix(f, file, "H_model_m_to_img1920x1080")?;
        let paired = f
            .get("paired_players_1280_image_is_same_frame")
            .and_then(|b| b.as_bool())
            .unwrap_or(false);
        out.insert(key.clone(), (h * t, paired));
    }
    Ok(out)
}

const MODES: [(&str, Option<f64>); 2] = [("flag", Some(16.0 / 9.0)), ("auto", None)];

fn dfl_keypoints(data: &Path, limit: Option<usize>, fig: &mut Figures) -> Result<(), Failure> {
    let dir = data.join("dfl/keypoints");
    let hs = dfl_homographies(&dir.join("homographies_105x68.json"))?;
    let mut keys: Vec<&String> = hs.keys().collect();
    if let Some(n) = limit {
        keys.truncate(n);
    }
    let files: Vec<PathBuf> = keys
        .iter()
        .map(|k| dir.join("images").join(format!("{k}.jpg")))
        .collect();
    let labels: BTreeMap<&String, Vec<(usize, [f64; 2])>> = keys
        .iter()
        .map(|k| {
            let path = dir.join("labels").join(format!("{k}.txt"));
            Ok((*k, read_dfl_keypoints(&path, 1920.0, 1080.0)?))
        })
        .collect::<Result<_, Failure>>()?;
    println!(
        "dfl/keypoints: {} frames (ground error against the fitted homographies; reprojection of the labelled keypoints that lie on markings, 1920x1080 pixels)",
        files.len()
    );
    for (mode, aspect) in MODES {
        let t = Instant::now();
        let calibs = calibrate_independent(&files, aspect)?;
        let frames: Vec<KnownFrame> = keys
            .iter()
            .zip(&calibs)
            .map(|(k, c)| {
                let h = &hs[*k].0;
                let (sw, sh) = (c.source_width as f64, c.source_height as f64);
                let err = |cam: Option<Camera>| {
                    cam.map(|cam| ground_error(&cam, h, 1920.0, 1080.0, sw, sh))
                };
                let kps = &labels[*k];
                Ok(KnownFrame {
                    group: dfl_match(k),
                    calibrated: c.calib.camera.is_some(),
                    error_m: err(c.camera()),
                    refused_error_m: err(c.refused_camera()),
                    keypoints_px: c
                        .camera()
                        .and_then(|cam| keypoint_errors(&cam, h, kps, (1920.0, 1080.0), (sw, sh))),
                })
            })
            .collect::<Result<_, Failure>>()?;
        let secs = t.elapsed().as_secs_f64();
        println!(
            " {} ({:.0} ms per frame on this machine, 2 threads)",
            if mode == "flag" {
                "with --display-aspect 16:9"
            } else {
                "aspect detected"
            },
            1e3 * secs / files.len().max(1) as f64
        );
        group_figures(fig, &format!("dfl_keypoints.{mode}"), &frames, "");
        if mode == "auto" {
            let detected = calibs
                .iter()
                .filter(|c| {
                    c.display_aspect
                        .is_some_and(|a| (a - 16.0 / 9.0).abs() < 1e-6)
                })
                .count();
            fig.set(
                "dfl_keypoints.auto.detected_16_9",
                detected as f64 / calibs.len().max(1) as f64,
            );
            println!(
                "  display aspect 16:9 detected on {detected} of {} frames",
                calibs.len()
            );
        }
    }
    Ok(())
}

fn dfl_boxes(data: &Path, limit: Option<usize>, fig: &mut Figures) -> Result<(), Failure> {
    let dir = data.join("dfl/boxes");
    let hs = dfl_homographies(&data.join("dfl/keypoints/homographies_105x68.json"))?;
    let mut files = list_frames(&dir.join("images")).map_err(input)?;
    if let Some(n) = limit {
        files.truncate(n);
    }
    println!(
        "dfl/boxes: {} frames (labelled athletes; ground error on the frames also in keypoints/)",
        files.len()
    );
    for (mode, aspect) in MODES {
        let calibs = calibrate_independent(&files, aspect)?;
        let mut rows: Vec<(String, bool, usize, usize)> = Vec::new(); // group, calibrated, feet, on pitch
        let mut paired: Vec<KnownFrame> = Vec::new();
        for (f, c) in files.iter().zip(&calibs) {
            let key = f
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            let group = dfl_match(&key);
            let label = dir.join("labels").join(format!("{key}.txt"));
            let boxes = read_yolo_labels(&label, c.source_width, c.source_height).map_err(input)?;
            let (mut feet, mut on) = (0usize, 0usize);
            if let Some(cam) = c.camera() {
                for b in boxes.iter().filter(|b| b.class != 0) {
                    feet += 1;
                    let ib = &b.image_box;
                    let (u, v) = (ib.x_px + ib.w_px / 2.0, ib.y_px + ib.h_px);
                    if cam
                        .pixel_to_ground(u, v)
                        .is_some_and(|g| g.0.abs() <= 54.5 && g.1.abs() <= 36.0)
                    {
                        on += 1;
                    }
                }
                if let Some((h, true)) = hs.get(&key) {
                    let (sw, sh) = (c.source_width as f64, c.source_height as f64);
                    paired.push(KnownFrame {
                        group: group.clone(),
                        calibrated: true,
                        error_m: Some(ground_error(&cam, h, 1920.0, 1080.0, sw, sh)),
                        refused_error_m: None,
                        keypoints_px: None,
                    });
                }
            } else if let Some((h, true)) = hs.get(&key) {
                let (sw, sh) = (c.source_width as f64, c.source_height as f64);
                paired.push(KnownFrame {
                    group: group.clone(),
                    calibrated: false,
                    error_m: None,
                    refused_error_m: c
                        .refused_camera()
                        .map(|cam| ground_error(&cam, h, 1920.0, 1080.0, sw, sh)),
                    keypoints_px: None,
                });
            }
            rows.push((group, c.calib.camera.is_some(), feet, on));
        }
        let prefix = format!("dfl_boxes.{mode}");
        println!(
            " {}",
            if mode == "flag" {
                "with --display-aspect 16:9"
            } else {
                "aspect detected"
            }
        );
        let mut emit = |name: &str, sel: &dyn Fn(&str) -> bool| {
            let these: Vec<&(String, bool, usize, usize)> =
                rows.iter().filter(|r| sel(&r.0)).collect();
            let n = these.len().max(1) as f64;
            let cal = these.iter().filter(|r| r.1).count() as f64 / n;
            let feet: usize = these.iter().map(|r| r.2).sum();
            let on: usize = these.iter().map(|r| r.3).sum();
            let share = on as f64 / feet.max(1) as f64;
            fig.set(format!("{prefix}.{name}.frames"), these.len() as f64);
            fig.set(format!("{prefix}.{name}.calibrated"), cal);
            fig.set(format!("{prefix}.{name}.feet_on_pitch"), share);
            println!(
                "  {name:<22} {:>4} frames  calibrated {:>5.1}%  labelled feet on the pitch (+2 m) {:>5.1}% of {feet}",
                these.len(),
                100.0 * cal,
                100.0 * share
            );
        };
        each_split(rows.iter().map(|r| r.0.as_str()), &mut emit);
        let all: Vec<&KnownFrame> = paired.iter().collect();
        known_figures(fig, &format!("{prefix}.paired"), &all);
        print_known(fig, &format!("{prefix}.paired"), "frames in keypoints/");
    }
    Ok(())
}

fn wc14(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    let file = data.join("wc14/16.gt.json");
    let v = read_json(&file)?;
    let h_wc = matrix(&v, &file, "H_world_m_to_image_1280x720")?;
    // WorldCup 2014: x in [0, 105], y away from the camera: x_sn = x - 52.5, y_sn = 34 - y.
    let h = h_wc * Matrix3::new(1.0, 0.0, 52.5, 0.0, -1.0, 34.0, 0.0, 0.0, 1.0);
    let calibs = calibrate_independent(&[data.join("wc14/16.jpg")], None)?;
    let c = &calibs[0];
    let err = c.camera().map(|cam| {
        ground_error(
            &cam,
            &h,
            1280.0,
            720.0,
            c.source_width as f64,
            c.source_height as f64,
        )
    });
    fig.set("wc14_16.calibrated", if err.is_some() { 1.0 } else { 0.0 });
    fig.set("wc14_16.mean_m", err.unwrap_or(100.0));
    match err {
        Some(e) => println!(
            "wc14/16.jpg: mean ground error {e:.3} m over the visible pitch (exact homography)"
        ),
        None => println!("wc14/16.jpg: refused: {}", reason(&c.calib.status)),
    }
    Ok(())
}

fn reason(s: &FrameStatus) -> String {
    match s {
        FrameStatus::Rejected { reason } => reason.clone(),
        FrameStatus::Ok => "fitted".into(),
        FrameStatus::Interpolated => "filled from neighbours".into(),
    }
}

fn broadcast(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    let labels: serde_json::Value = serde_json::from_str(BROADCAST_KEYPOINTS)
        .map_err(|e| Failure::Internal(anyhow::anyhow!("data/broadcast_keypoints.json: {e}")))?;
    let frames = labels["frames"].as_object().ok_or_else(|| {
        Failure::Internal(anyhow::anyhow!("data/broadcast_keypoints.json: no frames"))
    })?;
    let names: Vec<&String> = frames.keys().collect();
    let files: Vec<PathBuf> = names
        .iter()
        .map(|n| data.join("broadcast").join(n))
        .collect();
    let calibs = calibrate_independent(&files, None)?;
    println!("broadcast/: {} frames (reprojection error of hand-labelled keypoints, px at the frame's width)", files.len());
    let (mut ok, mut worst) = (0usize, 0.0f64);
    let mut means = Vec::new();
    for ((name, c), _) in names.iter().zip(&calibs).zip(&files) {
        let stem = name.split('.').next().unwrap_or(name);
        let Some(cam) = c.camera() else {
            println!("  {name:<20} refused: {}", reason(&c.calib.status));
            fig.set(format!("broadcast.frame.{stem}.calibrated"), 0.0);
            continue;
        };
        ok += 1;
        let pts: Vec<([f64; 2], [f64; 2])> = frames[name.as_str()]["points"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|p| {
                let m = p["pitch_m"].as_array()?;
                let q = p["pixel"].as_array()?;
                Some((
                    [m[0].as_f64()?, m[1].as_f64()?],
                    [q[0].as_f64()?, q[1].as_f64()?],
                ))
            })
            .collect();
        // The better of the labelling and its half-turn (the markings are symmetric).
        let err_of = |sign: f64| -> f64 {
            let e: Vec<f64> = pts
                .iter()
                .map(|(m, q)| {
                    cam.project(WorldPoint::new(sign * m[0], sign * m[1], 0.0))
                        .map(|p| (p.x_px - q[0]).hypot(p.y_px - q[1]))
                        .unwrap_or(1e4)
                })
                .collect();
            e.iter().sum::<f64>() / e.len().max(1) as f64
        };
        let e = err_of(1.0).min(err_of(-1.0));
        worst = worst.max(e);
        means.push(e);
        fig.set(format!("broadcast.frame.{stem}.calibrated"), 1.0);
        fig.set(format!("broadcast.frame.{stem}.reprojection_px"), e);
        println!(
            "  {name:<20} calibrated ({}), mean reprojection error {e:.1} px over {} keypoints ({}x{})",
            reason(&c.calib.status),
            pts.len(),
            c.source_width,
            c.source_height
        );
    }
    fig.set("broadcast.calibrated", ok as f64);
    fig.set(
        "broadcast.worst_reprojection_px",
        if means.is_empty() { f64::NAN } else { worst },
    );
    println!(
        "  calibrated {ok} of {}; worst mean reprojection error of the calibrated {worst:.1} px",
        files.len()
    );
    Ok(())
}

/// Calibrates a clip's frames (clip stage on) with the aspect given or detected.
fn calibrate_clip(files: &[PathBuf], aspect: Option<f64>) -> Result<Vec<CalibratedFrame>, Failure> {
    calibrate_files(
        files,
        &CalibParams::default(),
        FrameOptions {
            display_aspect: aspect,
            independent: false,
        },
        &|_| {},
    )
    .map_err(input)
}

/// Median over a grid of image points and over frames of |p(t) - (p(t-1) + p(t+1)) / 2| on the
/// pitch (points whose ground position is on the pitch + 5 m), metres.
fn jitter(calibs: &[CalibratedFrame]) -> f64 {
    let cams: Vec<Option<Camera>> = calibs.iter().map(|c| c.camera()).collect();
    let mut d = Vec::new();
    for t in 1..cams.len().saturating_sub(1) {
        let (Some(a), Some(b), Some(c)) = (&cams[t - 1], &cams[t], &cams[t + 1]) else {
            continue;
        };
        let (w, h) = (
            calibs[t].source_width as f64,
            calibs[t].source_height as f64,
        );
        for i in 0..32 {
            for j in 0..18 {
                let (u, v) = ((i as f64 + 0.5) * w / 32.0, (j as f64 + 0.5) * h / 18.0);
                let (Some(pa), Some(pb), Some(pc)) = (
                    a.pixel_to_ground(u, v),
                    b.pixel_to_ground(u, v),
                    c.pixel_to_ground(u, v),
                ) else {
                    continue;
                };
                if pb.0.abs() > 57.5 || pb.1.abs() > 39.0 {
                    continue;
                }
                d.push((pb.0 - 0.5 * (pa.0 + pc.0)).hypot(pb.1 - 0.5 * (pa.1 + pc.1)));
            }
        }
    }
    quantile(&d, 0.5)
}

fn clip_counts(calibs: &[CalibratedFrame]) -> (usize, usize, usize) {
    let with = calibs.iter().filter(|c| c.calib.camera.is_some()).count();
    let fitted = calibs
        .iter()
        .filter(|c| c.calib.status == FrameStatus::Ok)
        .count();
    let filled = calibs
        .iter()
        .filter(|c| c.calib.status == FrameStatus::Interpolated)
        .count();
    (with, fitted, filled)
}

/// The identities shipped for SNMOT-060, whose copy in `../shared` has no gameinfo.ini (id 18
/// is the ball).
const SNMOT060_GAMEINFO: &str = include_str!("../../tests/data/snmot060/gameinfo.ini");

/// SNMOT-060's `gt/gt.txt` as ground truth (MOT reader, cut to the frames present), with the
/// shipped identities.
fn snmot060_gt(seq: &Path) -> Result<MotSequence, Failure> {
    let label = Path::new("tests/data/snmot060/gameinfo.ini");
    let ids = parse_gameinfo(label, SNMOT060_GAMEINFO).map_err(input)?;
    mot_sequence_with(seq, Some((label.to_path_buf(), ids)), Split::Valid).map_err(input)
}

/// The athlete boxes of SNMOT-060's `gt/gt.txt` on frames 1..=`frames`, as (frame, id, box);
/// the ball left out.
fn snmot060_boxes(seq: &Path, frames: usize) -> Result<Vec<(usize, u32, ImageBox)>, Failure> {
    let gt = snmot060_gt(seq)?;
    Ok(gt
        .labels
        .persons
        .iter()
        .filter(|p| p.attributes.role != Role::Ball)
        .filter_map(|p| {
            let frame = ImageId::parse(&p.image_id)?.frame as usize;
            let b = p.bbox_image.as_ref()?.to_box();
            (frame >= 1 && frame <= frames).then_some((frame, p.track_id as u32, b))
        })
        .collect())
}

fn snmot060(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    let seq = data.join("sequences/snmot060");
    let files = list_frames(&seq.join("img1")).map_err(input)?;
    let t = Instant::now();
    let calibs = calibrate_clip(&files, None)?;
    let ms = 1e3 * t.elapsed().as_secs_f64() / files.len().max(1) as f64;
    let (with, fitted, filled) = clip_counts(&calibs);
    let n = files.len().max(1) as f64;
    let jit = jitter(&calibs);
    // Feet of the MOT boxes through the cameras, speed between consecutive frames.
    let mut feet: HashMap<(u32, u32), (f64, f64, f64)> = HashMap::new();
    for (frame, id, b) in snmot060_boxes(&seq, calibs.len())? {
        let Some(cam) = calibs[frame - 1].camera() else {
            continue;
        };
        if let Some(g) = cam.pixel_to_ground(b.x_px + b.w_px / 2.0, b.y_px + b.h_px) {
            feet.insert((id, frame as u32), (g.0, g.1, b.h_px));
        }
    }
    // Also on the pairs whose box keeps its height (within 2 px): where the annotated box
    // grows or shrinks its bottom jumps whatever the camera.
    let (mut pairs, mut slow, mut steady, mut steady_slow) = (0usize, 0usize, 0usize, 0usize);
    for (&(id, frame), g) in &feet {
        if let Some(n) = feet.get(&(id, frame + 1)) {
            pairs += 1;
            let ok = (n.0 - g.0).hypot(n.1 - g.1) * 25.0 <= 12.0;
            slow += usize::from(ok);
            if (n.2 - g.2).abs() <= 2.0 {
                steady += 1;
                steady_slow += usize::from(ok);
            }
        }
    }
    let share = slow as f64 / pairs.max(1) as f64;
    let steady_share = steady_slow as f64 / steady.max(1) as f64;
    fig.set("snmot060.feet_speed_ok_steady_boxes", steady_share);
    fig.set("snmot060.with_camera", with as f64 / n);
    fig.set("snmot060.fitted", fitted as f64 / n);
    fig.set("snmot060.filled", filled as f64 / n);
    fig.set("snmot060.jitter_median_m", jit);
    fig.set("snmot060.feet_speed_ok", share);
    fig.set("snmot060.calibration_ms_per_frame", ms);
    println!(
        "sequences/snmot060: {} frames, camera on {with} ({fitted} fitted, {filled} filled from neighbours), jitter median {jit:.3} m, projected feet <= 12 m/s in {:.1}% of {pairs} frame pairs ({:.1}% of the {steady} whose box keeps its height within 2 px) ({ms:.0} ms per frame on this machine)",
        files.len(),
        100.0 * share,
        100.0 * steady_share
    );
    Ok(())
}

fn video(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    let dir = data.join("video");
    let mut videos: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("{}: cannot read", dir.display()))
        .map_err(Failure::Input)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mp4"))
        .collect();
    videos.sort();
    let tmp = std::env::temp_dir().join(format!("gsr-real-report-{}", std::process::id()));
    for v in &videos {
        let name = v
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let out = tmp.join(&name);
        std::fs::create_dir_all(&out)
            .map_err(|e| input(anyhow::anyhow!("{}: {e}", out.display())))?;
        let status = std::process::Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-i"])
            .arg(v)
            .args(["-q:v", "2"])
            .arg(out.join("%06d.jpg"))
            .status();
        match status {
            Ok(s) if s.success() => {}
            Ok(s) => {
                let _ = std::fs::remove_dir_all(&tmp);
                return Err(input(anyhow::anyhow!(
                    "{}: ffmpeg failed ({s})",
                    v.display()
                )));
            }
            Err(e) => {
                let _ = std::fs::remove_dir_all(&tmp);
                return Err(input(anyhow::anyhow!(
                    "{}: video needs ffmpeg (apt install ffmpeg): {e}",
                    v.display()
                )));
            }
        }
        let files = list_frames(&out).map_err(input)?;
        let calibs = calibrate_clip(&files, None);
        let calibs = match calibs {
            Ok(c) => c,
            Err(e) => {
                let _ = std::fs::remove_dir_all(&tmp);
                return Err(e);
            }
        };
        let (with, fitted, filled) = clip_counts(&calibs);
        let n = files.len().max(1) as f64;
        let jit = jitter(&calibs);
        let key = name.replace('.', "_");
        fig.set(format!("video.{key}.with_camera"), with as f64 / n);
        fig.set(format!("video.{key}.fitted"), fitted as f64 / n);
        fig.set(format!("video.{key}.jitter_median_m"), jit);
        println!(
            "video/{name}.mp4: {} frames, camera on {with} ({fitted} fitted, {filled} filled), jitter median {jit:.3} m",
            files.len()
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}

fn sequences(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    for name in ["lei_liv_512", "ind_tha"] {
        let files = list_frames(&data.join("sequences").join(name)).map_err(input)?;
        for (mode, aspect) in MODES {
            let calibs = calibrate_clip(&files, aspect)?;
            let (with, fitted, filled) = clip_counts(&calibs);
            let n = files.len().max(1) as f64;
            let jit = jitter(&calibs);
            fig.set(
                format!("sequences.{name}.{mode}.with_camera"),
                with as f64 / n,
            );
            fig.set(format!("sequences.{name}.{mode}.fitted"), fitted as f64 / n);
            fig.set(format!("sequences.{name}.{mode}.jitter_median_m"), jit);
            println!(
                "sequences/{name} ({}): {} frames, camera on {with} ({fitted} fitted, {filled} filled), jitter median {jit:.3} m",
                if mode == "flag" { "--display-aspect 16:9" } else { "aspect detected" },
                files.len()
            );
        }
    }
    Ok(())
}

fn lines(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    for (dir, key, unlabelled) in [
        ("sn22_lines", "sn22.labelled_acc5", false),
        ("sn22_lines", "sn22.unlabelled_acc5", true),
        ("wc14/test_lines", "wc14_lines.unlabelled_acc5", true),
    ] {
        let s = super::eval_calib::eval_lines(&data.join(dir), unlabelled, None)?;
        let acc = s.accuracy();
        fig.set(key, acc[0]);
        println!(
            "{dir} ({}): {} frames, acc@5 {:.2}%, acc@10 {:.2}%, acc@20 {:.2}%",
            if unlabelled {
                "classes removed"
            } else {
                "labelled"
            },
            s.images,
            100.0 * acc[0],
            100.0 * acc[1],
            100.0 * acc[2]
        );
    }
    Ok(())
}

/// Share of the smaller box two labelled athletes must share for both to count as "in a crowd".
const CROWD_OVERLAP: f64 = 0.1;

/// Labelled athletes in a crowd (their box overlaps another labelled box by at least
/// [`CROWD_OVERLAP`] of the smaller one) and how many of them the predictions found at IoU 0.5.
fn crowd_counts(gt: &[DetectionBox], pred: &[DetectionBox]) -> (u64, u64) {
    let overlap = |a: &ImageBox, b: &ImageBox| {
        let small = a.area_px2().min(b.area_px2());
        if small <= 0.0 {
            0.0
        } else {
            a.intersection_px2(b) / small
        }
    };
    let crowded: Vec<bool> = gt
        .iter()
        .enumerate()
        .map(|(i, g)| {
            gt.iter()
                .enumerate()
                .any(|(j, o)| i != j && overlap(&g.image_box, &o.image_box) >= CROWD_OVERLAP)
        })
        .collect();
    let found = match_image(gt, pred, DEFAULT_IOU_THRESHOLD)
        .iter()
        .filter(|m| crowded[m.gt_index])
        .count() as u64;
    (crowded.iter().filter(|&&c| c).count() as u64, found)
}

/// The detection figures of summed counts and crowd counts (labelled in crowds, found), as
/// figures `{prefix}.{precision,recall,f1,crowd_recall}`, and their text for the report line.
fn detection_figures(
    fig: &mut Figures,
    prefix: &str,
    c: &DetectionCounts,
    (crowd, crowd_found): (u64, u64),
) -> String {
    let sc = c.scores();
    fig.set(format!("{prefix}.precision"), sc.precision);
    fig.set(format!("{prefix}.recall"), sc.recall);
    fig.set(format!("{prefix}.f1"), sc.f1);
    let crowd_recall = crowd_found as f64 / (crowd as f64).max(1.0);
    fig.set(format!("{prefix}.crowd_recall"), crowd_recall);
    format!(
        "precision {:>5.1}%  recall {:>5.1}%  F1 {:.3}  ({} of {} labelled found, {} false); in crowds {crowd_found} of {crowd} found ({:.1}%)",
        100.0 * sc.precision,
        100.0 * sc.recall,
        sc.f1,
        c.tp,
        c.tp + c.fn_,
        c.fp,
        100.0 * crowd_recall
    )
}

/// The role figures of summed role counts, as figures `{prefix}.{accuracy,
/// goalkeeper_recall,referee_recall,player_recall}` (0 without boxes of that role), and their
/// text for the report line.
fn role_figures(fig: &mut Figures, prefix: &str, c: &RoleCounts) -> String {
    fig.set(format!("{prefix}.accuracy"), c.accuracy().unwrap_or(0.0));
    let mut parts = vec![format!(
        "role accuracy {:>5.1}% ({} of {})",
        100.0 * c.accuracy().unwrap_or(0.0),
        c.correct(),
        c.matched()
    )];
    for r in [Role::Goalkeeper, Role::Referee, Role::Player] {
        let (found, total) = c.of_role(r);
        fig.set(
            format!("{prefix}.{}_recall", r.as_str()),
            c.recall(r).unwrap_or(0.0),
        );
        parts.push(format!(
            "{} {:>5.1}% ({found} of {total})",
            r.as_str(),
            100.0 * c.recall(r).unwrap_or(0.0)
        ));
    }
    parts.join("  ")
}

/// Athlete detection on real frames, IoU 0.5: the `dfl/boxes` frames as `gsr detect
/// --independent --display-aspect 16:9` sees them, against their labelled athletes (the ball
/// left out, and the people the detector puts beyond the lines, role `other`, left out as the
/// labels leave them out), per split and per match; and SNMOT-060 as one clip against its
/// `gt.txt` boxes (the ball, id 18, left out; every prediction kept).
fn detection(data: &Path, limit: Option<usize>, fig: &mut Figures) -> Result<(), Failure> {
    let params = DetectParams::default();
    let dir = data.join("dfl/boxes");
    let mut files = list_frames(&dir.join("images")).map_err(input)?;
    if let Some(n) = limit {
        files.truncate(n);
    }
    let t = Instant::now();
    let options = FrameOptions {
        display_aspect: Some(16.0 / 9.0),
        independent: true,
    };
    let clip =
        calibrate_clip_files(&files, &CalibParams::default(), options, &|_| {}).map_err(input)?;
    let identify = IdentifyParams::default();
    let detected =
        detect_and_observe_files(&files, &clip, &params, &identify, &|_| {}).map_err(input)?;
    let ms = 1e3 * t.elapsed().as_secs_f64() / files.len().max(1) as f64;
    let mut rows: Vec<(String, DetectionCounts, (u64, u64), RoleCounts)> = Vec::new();
    for (f, d) in files.iter().zip(&detected) {
        let key = f
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let label = dir.join("labels").join(format!("{key}.txt"));
        let (gt, gt_roles): (Vec<DetectionBox>, Vec<Option<Role>>) =
            read_yolo_labels(&label, d.width, d.height)
                .map_err(input)?
                .into_iter()
                .filter(|b| b.class != 0)
                .map(|b| (DetectionBox::new(b.image_box, None), yolo_role(b.class)))
                .unzip();
        let attrs = identify_frame(&d.detections, &d.evidence, &params, &identify);
        let (pred, pred_roles): (Vec<DetectionBox>, Vec<Option<Role>>) = d
            .detections
            .iter()
            .zip(&attrs)
            .filter(|(x, _)| !x.is_beyond_lines(&params))
            .map(|(x, a)| (DetectionBox::new(x.image_box, x.pitch), Some(a.role)))
            .unzip();
        let matches = match_image(&gt, &pred, DEFAULT_IOU_THRESHOLD);
        rows.push((
            dfl_match(&key),
            DetectionCounts::from_matches(gt.len(), pred.len(), &matches),
            crowd_counts(&gt, &pred),
            RoleCounts::of_matches(&matches, &gt_roles, &pred_roles),
        ));
    }
    println!(
        "detection on dfl/boxes: {} frames, IoU 0.5, people beyond the lines (role other) left out ({ms:.0} ms per frame for calibration, detection and the kit and number reads, 2 threads)",
        files.len()
    );
    let mut role_lines = Vec::new();
    let mut emit = |name: &str, sel: &dyn Fn(&str) -> bool| {
        let mut c = DetectionCounts::default();
        let mut roles = RoleCounts::default();
        let (mut n, mut crowd, mut crowd_found) = (0, 0, 0);
        for (_, r, (g, f), rc) in rows.iter().filter(|r| sel(&r.0)) {
            c.merge(r);
            roles.merge(rc);
            n += 1;
            crowd += g;
            crowd_found += f;
        }
        let line = detection_figures(
            fig,
            &format!("detection.dfl_boxes.{name}"),
            &c,
            (crowd, crowd_found),
        );
        println!("  {name:<22} {n:>4} frames  {line}");
        let line = role_figures(fig, &format!("roles.dfl_boxes.{name}"), &roles);
        role_lines.push(format!("  {name:<22} {n:>4} frames  {line}"));
    };
    each_split(rows.iter().map(|r| r.0.as_str()), &mut emit);
    println!(
        "roles on dfl/boxes (each frame a still, `gsr detect --independent` as above): matched boxes, people beyond the lines left out"
    );
    for l in role_lines {
        println!("{l}");
    }
    // SNMOT-060 as a clip.
    let seq = data.join("sequences/snmot060");
    let files = list_frames(&seq.join("img1")).map_err(input)?;
    let options = FrameOptions {
        display_aspect: None,
        independent: false,
    };
    let clip =
        calibrate_clip_files(&files, &CalibParams::default(), options, &|_| {}).map_err(input)?;
    let detected = detect_files(&files, &clip, &params, &|_| {}).map_err(input)?;
    let mut gt: Vec<Vec<DetectionBox>> = vec![Vec::new(); files.len()];
    for (frame, _, b) in snmot060_boxes(&seq, files.len())? {
        gt[frame - 1].push(DetectionBox::new(b, None));
    }
    let mut c = DetectionCounts::default();
    let (mut crowd, mut crowd_found) = (0, 0);
    for (g, d) in gt.iter().zip(&detected) {
        let pred: Vec<DetectionBox> = d
            .detections
            .iter()
            .map(|x| DetectionBox::new(x.image_box, x.pitch))
            .collect();
        c.merge(&DetectionCounts::of_image(g, &pred, DEFAULT_IOU_THRESHOLD));
        let (n, f) = crowd_counts(g, &pred);
        crowd += n;
        crowd_found += f;
    }
    let line = detection_figures(fig, "detection.snmot060", &c, (crowd, crowd_found));
    println!(
        "detection on sequences/snmot060: {} frames, IoU 0.5  {line}",
        files.len()
    );
    Ok(())
}

/// Tracking on SNMOT-060 as `gsr run --format mot` makes it (defaults, 25 fps): every athlete
/// of every frame, scored in image space (box IoU) by the evaluator against `gt.txt` with the
/// shipped identities (the ball left out): HOTA, DetA, AssA, MOTA, IDF1, identity switches,
/// and fragmentation (predicted tracks matched to a true track, averaged over the true tracks
/// matched at all).
fn tracking(data: &Path, fig: &mut Figures) -> Result<(), Failure> {
    let seq = data.join("sequences/snmot060");
    let files = list_frames(&seq.join("img1")).map_err(input)?;
    let gt = snmot060_gt(&seq)?;
    let t = Instant::now();
    let run = run_clip(&files, None, &RunParams::at_fps(25.0), &|_| {}).map_err(input)?;
    let ms = 1e3 * t.elapsed().as_secs_f64() / files.len().max(1) as f64;
    let rows = mot_rows(&GameState::from_tracks(&run.tracks));
    let preds = mot_predictions(&rows, Split::Valid);
    let params = EvalParams {
        space: EvalSpace::Image,
        ..EvalParams::default()
    };
    let sc = score_sequence(
        "snmot060",
        &gt.labels,
        &preds,
        &params,
        Split::Valid,
        &seq.join("gt/gt.txt"),
        Path::new("(gsr run predictions)"),
    )
    .map_err(input)?;
    let h = &sc.result;
    let (hota, det_a, ass_a) = (mean(&h.hota), mean(&h.det_a), mean(&h.ass_a));
    let (c, i) = (&sc.clear, &sc.identity);
    let k = "tracking.snmot060";
    fig.set(format!("{k}.hota"), hota);
    fig.set(format!("{k}.det_a"), det_a);
    fig.set(format!("{k}.ass_a"), ass_a);
    fig.set(format!("{k}.mota"), c.mota);
    fig.set(format!("{k}.idf1"), i.idf1);
    fig.set(format!("{k}.idsw"), c.counts.idsw as f64);
    fig.set(format!("{k}.tracks_per_gt"), c.tracks_per_gt);
    fig.set(format!("{k}.pred_tracks"), sc.counts.pred_ids as f64);
    fig.set(format!("{k}.gt_tracks"), sc.counts.gt_ids as f64);
    fig.set(format!("{k}.det_precision"), c.precision);
    fig.set(format!("{k}.det_recall"), c.recall);
    fig.set(format!("{k}.det_f1"), c.f1);
    fig.set(format!("{k}.ms_per_frame"), ms);
    // Identification of the same run against the labels of tests/data/snmot060/gameinfo.ini.
    let ided = mot_identified_predictions(&GameState::from_tracks(&run.tracks), Split::Valid);
    let a = attribute_counts(&gt.labels.persons, &ided.records);
    let k = "identification.snmot060";
    // A share without a denominator is left out (no NaN among the figures).
    for (name, v) in [
        ("team", a.team_accuracy()),
        ("role", a.role_accuracy()),
        ("jersey_precision", a.jersey_precision()),
        ("jersey_recall", a.jersey_recall()),
    ] {
        if v.is_finite() {
            fig.set(format!("{k}.{name}"), v);
        }
    }
    let ident_line = format!(
        "identification on sequences/snmot060 (the same run, against the labels of tests/data/snmot060/gameinfo.ini; {} matched boxes): team {:.1}% ({} of {} players and keepers), role {:.2}% ({} of {}), jersey tracklets {} of {} given right (precision {:.1}%), {} of {} numbered players found (recall {:.1}%)",
        a.matched,
        100.0 * a.team_accuracy(),
        a.team_right,
        a.team_total,
        100.0 * a.role_accuracy(),
        a.role_right,
        a.matched,
        a.tracks_given_right,
        a.tracks_given,
        100.0 * a.jersey_precision(),
        a.tracks_found,
        a.tracks_numbered,
        100.0 * a.jersey_recall(),
    );
    println!(
        "tracking on sequences/snmot060 ({} frames, gsr run defaults, image space, ball left out): HOTA {:.1} (DetA {:.1}, AssA {:.1}), MOTA {:.1}, IDF1 {:.1}, {} identity switches, {} predicted tracks for {} true ones, {:.2} predicted tracks per true track; detection at IoU 0.5 precision {:.1}% recall {:.1}% F1 {:.3} ({ms:.0} ms per frame for the whole pipeline)",
        files.len(),
        100.0 * hota,
        100.0 * det_a,
        100.0 * ass_a,
        100.0 * c.mota,
        100.0 * i.idf1,
        c.counts.idsw,
        sc.counts.pred_ids,
        sc.counts.gt_ids,
        c.tracks_per_gt,
        100.0 * c.precision,
        100.0 * c.recall,
        c.f1
    );
    println!("{ident_line}");
    Ok(())
}

/// Figures beyond their floors, as messages.
fn check_floors(
    fig: &Figures,
    floors: &serde_json::Value,
    file: &Path,
) -> Result<Vec<String>, Failure> {
    let obj = floors.as_object().ok_or_else(|| {
        input(anyhow::anyhow!(
            "{}: floors must be a JSON object",
            file.display()
        ))
    })?;
    let mut bad = Vec::new();
    for (key, rule) in obj {
        if key.starts_with('_') {
            continue;
        }
        let Some(v) = fig.0.get(key) else {
            bad.push(format!("{key}: not measured"));
            continue;
        };
        let min = rule.get("min").and_then(|m| m.as_f64());
        let max = rule.get("max").and_then(|m| m.as_f64());
        if min.is_none() && max.is_none() {
            return Err(input(anyhow::anyhow!(
                "{}: {key}: give \"min\" or \"max\"",
                file.display()
            )));
        }
        if !v.is_finite() || min.is_some_and(|m| *v < m) || max.is_some_and(|m| *v > m) {
            bad.push(format!("{key} = {v:.4} (floor {rule})"));
        }
    }
    Ok(bad)
}

/// One section of the report: adds its figures.
type Section<'a> = dyn Fn(&mut Figures) -> Result<(), Failure> + 'a;

pub fn run(a: RealReportArgs) -> Result<(), Failure> {
    if !a.data.join("README.md").exists() {
        return Err(input(anyhow::anyhow!(
            "{}: no real material here (expected the ../shared/realdata layout with its README.md)",
            a.data.display()
        )));
    }
    let floors = a.floors.as_deref().map(read_json).transpose()?;
    let all = [
        "dfl-keypoints",
        "dfl-boxes",
        "wc14",
        "broadcast",
        "snmot060",
        "video",
        "sequences",
        "lines",
        "detection",
        "tracking",
    ];
    for s in &a.only {
        if !all.contains(&s.as_str()) {
            return Err(input(anyhow::anyhow!(
                "--only: unknown section {s:?} (one of {})",
                all.join(", ")
            )));
        }
    }
    let on = |s: &str| a.only.is_empty() || a.only.iter().any(|o| o == s);
    let mut fig = Figures::default();
    let mut seconds = serde_json::Map::new();
    let t_all = Instant::now();
    let sections: [(&str, &Section); 10] = [
        ("dfl-keypoints", &|f| dfl_keypoints(&a.data, a.limit, f)),
        ("dfl-boxes", &|f| dfl_boxes(&a.data, a.limit, f)),
        ("wc14", &|f| wc14(&a.data, f)),
        ("broadcast", &|f| broadcast(&a.data, f)),
        ("snmot060", &|f| snmot060(&a.data, f)),
        ("video", &|f| video(&a.data, f)),
        ("sequences", &|f| sequences(&a.data, f)),
        ("lines", &|f| lines(&a.data, f)),
        ("detection", &|f| detection(&a.data, a.limit, f)),
        ("tracking", &|f| tracking(&a.data, f)),
    ];
    for (name, run) in sections {
        if !on(name) {
            continue;
        }
        let t = Instant::now();
        run(&mut fig)?;
        seconds.insert(
            name.to_string(),
            json!((t.elapsed().as_secs_f64() * 10.0).round() / 10.0),
        );
    }
    println!("report made in {:.0} s", t_all.elapsed().as_secs_f64());
    let commit = a.commit.clone().or_else(|| {
        std::process::Command::new("git")
            .args(["rev-parse", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    });
    if let Some(path) = &a.json {
        let figures: serde_json::Map<String, serde_json::Value> = fig
            .0
            .iter()
            .map(|(k, v)| {
                (
                    k.clone(),
                    if v.is_finite() {
                        json!((v * 1e4).round() / 1e4)
                    } else {
                        serde_json::Value::Null
                    },
                )
            })
            .collect();
        let doc = json!({
            "commit": commit,
            "data": a.data.display().to_string(),
            "tune_matches": TUNE_MATCHES,
            "seconds": seconds,
            "figures": figures,
        });
        let bytes = serde_json::to_vec_pretty(&doc).map_err(|e| Failure::Internal(e.into()))?;
        write_atomic(path, &bytes).map_err(input)?;
    }
    if let (Some(floors), Some(file)) = (floors, a.floors.as_deref()) {
        let bad = check_floors(&fig, &floors, file)?;
        if !bad.is_empty() {
            for b in &bad {
                eprintln!("below floor: {b}");
            }
            return Err(Failure::Internal(anyhow::anyhow!(
                "{} real-footage figure(s) beyond their floors in {}",
                bad.len(),
                file.display()
            )));
        }
        println!("every figure within its floor ({})", file.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::with_angles(3.0, 72.0, 0.5, 1800.0, [960.0, 540.0], [0.5, 57.0, -17.0])
    }

    /// A label line with the given (vertex, pixel of a 1920x1080 frame) visible.
    fn label(points: &[(usize, [f64; 2])]) -> String {
        let mut s = String::from("0 0.5 0.5 1 1");
        for j in 0..32 {
            match points.iter().find(|(k, _)| *k == j) {
                Some((_, p)) => s += &format!(" {} {} 2", p[0] / 1920.0, p[1] / 1080.0),
                None => s += " 0.5 0.5 0",
            }
        }
        s
    }

    #[test]
    fn keypoint_errors_measure_both_cameras_on_well_defined_points() {
        let cam = camera();
        let h = *cam.ground_homography().unwrap().pitch_to_image_matrix();
        // Vertices 9 (left penalty spot), 11 (no marking crossing), 14, 15, 31, 32.
        let pts: Vec<(usize, [f64; 2])> = [8usize, 10, 13, 14, 30, 31]
            .iter()
            .map(|&j| {
                let w = DFL_KEYPOINTS_M[j].unwrap_or([-36.0, -9.16]);
                let p = cam.project(WorldPoint::new(w[0], w[1], 0.0)).unwrap();
                (j, [p.x_px, p.y_px])
            })
            .collect();
        let dir = std::env::temp_dir().join(format!("gsr-kp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("k.txt");
        std::fs::write(&path, label(&pts)).unwrap();
        let read = read_dfl_keypoints(&path, 1920.0, 1080.0).unwrap();
        assert_eq!(read.len(), 6);
        let e = keypoint_errors(&cam, &h, &read, (1920.0, 1080.0), (1920.0, 1080.0)).unwrap();
        assert!(
            e.camera_px < 1e-6 && e.homography_px < 1e-6,
            "{:?}",
            (e.camera_px, e.homography_px)
        );
        // A camera for a 960x540 image of the same frame: the pixels are scaled back.
        let half = cam.clone().rescaled(0.5, 0.5);
        let e = keypoint_errors(&half, &h, &read, (1920.0, 1080.0), (960.0, 540.0)).unwrap();
        assert!(e.camera_px < 1e-6, "{}", e.camera_px);
        // Every labelled point 6 px to the right: both errors are 6 px (vertex 11 left out,
        // else its misplaced label would show).
        let moved: Vec<(usize, [f64; 2])> =
            read.iter().map(|(j, p)| (*j, [p[0] + 6.0, p[1]])).collect();
        let e = keypoint_errors(&cam, &h, &moved, (1920.0, 1080.0), (1920.0, 1080.0)).unwrap();
        assert!((e.camera_px - 6.0).abs() < 1e-6 && (e.homography_px - 6.0).abs() < 1e-6);
        // Only a vertex that is no marking crossing: nothing to measure.
        assert!(keypoint_errors(
            &cam,
            &h,
            &[(10, [5.0, 5.0])],
            (1920.0, 1080.0),
            (1920.0, 1080.0)
        )
        .is_none());
        std::fs::remove_dir_all(&dir).ok();
    }

    fn message<T>(r: Result<T, Failure>) -> String {
        match r {
            Err(Failure::Input(e)) => format!("{e:#}"),
            Err(Failure::Internal(e)) => panic!("internal error {e:#}"),
            Ok(_) => panic!("accepted"),
        }
    }

    #[test]
    fn malformed_keypoint_labels_name_the_file_and_the_value() {
        let dir = std::env::temp_dir().join(format!("gsr-kp-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let short = dir.join("short.txt");
        std::fs::write(&short, "0 0.5 0.5 1 1 0.2 0.3 2").unwrap();
        let e = message(read_dfl_keypoints(&short, 1920.0, 1080.0));
        assert!(e.contains("short.txt") && e.contains("found 8"), "{e}");
        let bad = dir.join("bad.txt");
        std::fs::write(&bad, label(&[]).replacen("0.5", "x", 1)).unwrap();
        let e = message(read_dfl_keypoints(&bad, 1920.0, 1080.0));
        assert!(e.contains("bad.txt") && e.contains("value 2"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn keypoint_table_is_symmetric_about_the_centre() {
        // The 28 well-defined vertices: every one's point reflection through the centre spot
        // is in the table too, and all lie on the 105x68 m pitch.
        let pts: Vec<[f64; 2]> = DFL_KEYPOINTS_M.iter().flatten().copied().collect();
        assert_eq!(pts.len(), 28);
        for p in &pts {
            assert!(
                pts.iter()
                    .any(|q| (q[0] + p[0]).abs() < 1e-9 && (q[1] + p[1]).abs() < 1e-9),
                "{p:?}"
            );
            assert!(p[0].abs() <= 52.5 && p[1].abs() <= 34.0);
        }
    }
}
