//! `gsr run`: the whole pipeline (calibration, detection, tracking, identification) over clips,
//! written as SoccerNet-GSR predictions plus a summary per clip, with any stage replaceable by
//! the ground truth of a SoccerNet sequence (`--oracle`). An input is a sequence folder
//! (SNGS-XXX with img1/), a split root (a folder of sequence folders: every sequence, in
//! parallel), a plain folder of frames, or a video file (decoded by an `ffmpeg` subprocess).
//! Frame numbers (and so image ids) are the frames' positions in name order, 1-based.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use clap::Args;
use rayon::prelude::*;

use super::calib::{frame_bar, parse_aspect};
use super::render::{frame_boxes, render_clip, write_overlays, RenderOptions};
use super::track::sequence_of;
use super::Failure;
use gsr::dataset::{
    game_state_records, list_frames, mot_rows, prediction_path, read_labels, write_atomic,
    write_mot, write_predictions, Split, LABELS_FILE,
};
use gsr::pipeline::calibration::FrameOptions;
use gsr::pipeline::oracle::{GroundTruth, Oracles};
use gsr::pipeline::run::{run_clip, ClipRun, RunParams};
use gsr::state::{GameState, Role};

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Sequence folders (SNGS-XXX, frames in img1/), split roots (folders of sequence
    /// folders), frame folders or video files; one clip each (every sequence of a split root).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Prediction root: writes ROOT/SoccerNetGS-<split>/<tracker>/<sequence>.json and
    /// ROOT/summary/<split>-<tracker>/<sequence>.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Split the image ids are made for.
    #[arg(long, default_value = "valid")]
    pub split: String,
    /// Tracker folder name.
    #[arg(long, default_value = "gsr")]
    pub tracker: String,
    /// What to write: gsr (SoccerNet-GSR JSON, athletes with a pitch position only), mot
    /// (MOT rows frame,id,x,y,w,h,conf,-1,-1,-1 in ROOT/SoccerNetGS-<split>/<tracker>/<input
    /// folder name>.txt: every athlete, also on frames without a camera) or both.
    #[arg(long, value_enum, default_value = "gsr")]
    pub format: OutputFormat,
    /// Frame rate of the clips (the tracker's frame-counted settings are scaled to it).
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
    /// Display aspect of squashed frames (e.g. 16:9).
    #[arg(long, value_parser = parse_aspect)]
    pub display_aspect: Option<f64>,
    /// Stages replaced by the sequence's ground truth, comma-separated: calibration,
    /// detection, tracking (implies detection), team, role, jersey.
    #[arg(long, default_value = "none")]
    pub oracle: String,
    /// The inputs' images are unrelated frames, not clips: each image is run as a clip of
    /// one frame (its own grass model, camera search and team split).
    #[arg(long)]
    pub independent: bool,
    /// Run sequences again even when their predictions and summary exist.
    #[arg(long)]
    pub force: bool,
    /// Also write every frame with its athletes as DIR/<input folder name>/<stem>.jpg: boxes
    /// coloured by team (left blue, right red; goalkeepers lighter), referees yellow, other
    /// grey, labelled with track id, role/side and jersey number.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Write the minimap animation DIR/<sequence>.gif (frame with boxes beside the top view;
    /// ground truth faint where the sequence has it) and PNGs of chosen frames.
    #[arg(long)]
    pub render: Option<PathBuf>,
    /// Frames (1-based, comma-separated) written as PNG by --render (default: first, middle,
    /// last).
    #[arg(long, value_delimiter = ',')]
    pub render_frames: Vec<u32>,
    /// Every N-th frame goes into the animation.
    #[arg(long, default_value_t = 2)]
    pub render_step: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// No per-clip lines either (callers that print their own table).
    #[arg(skip)]
    pub silent: bool,
}

impl RunArgs {
    /// The arguments of `gsr run --out OUT -- INPUTS...` with every other option at its
    /// command-line default (parsed by the same definition, so the two cannot drift apart).
    pub fn with_defaults(inputs: &[PathBuf], out: &Path) -> RunArgs {
        use clap::FromArgMatches;
        let mut argv: Vec<std::ffi::OsString> = vec!["run".into(), "--out".into(), out.into()];
        argv.push("--".into());
        argv.extend(inputs.iter().map(|p| p.clone().into_os_string()));
        let matches = <RunArgs as Args>::augment_args(clap::Command::new("run"))
            .try_get_matches_from(argv)
            .expect("fixed arguments of gsr run parse");
        RunArgs::from_arg_matches(&matches).expect("matches of RunArgs' own definition")
    }
}

/// The prediction files `gsr run` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutputFormat {
    /// SoccerNet-GSR JSON.
    Gsr,
    /// MOT rows (SoccerNet-Tracking).
    Mot,
    /// Both files.
    Both,
}

impl OutputFormat {
    fn gsr(self) -> bool {
        matches!(self, OutputFormat::Gsr | OutputFormat::Both)
    }
    fn mot(self) -> bool {
        matches!(self, OutputFormat::Mot | OutputFormat::Both)
    }
}

/// Where the MOT rows of a clip go: next to its JSON, named after the input folder (the
/// sequence name of a SoccerNet-Tracking folder), or after the clip for --independent images.
pub fn mot_path(out: &Path, split: Split, tracker: &str, name: &str) -> PathBuf {
    prediction_path(out, split, tracker, name).with_extension("txt")
}

/// Video file extensions read through ffmpeg.
const VIDEO_EXTENSIONS: [&str; 8] = ["mp4", "mkv", "avi", "mov", "webm", "ts", "m4v", "mpg"];

fn is_video(p: &Path) -> bool {
    p.is_file()
        && p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| VIDEO_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Where a clip's frames come from.
#[derive(Debug, Clone)]
enum Source {
    Frames(Vec<PathBuf>),
    Video(PathBuf),
}

/// One clip to run.
#[derive(Debug, Clone)]
struct Clip {
    /// The input folder (or video file) the clip came from.
    input: PathBuf,
    /// Folder name for overlays.
    folder: String,
    source: Source,
    name: String,
    number: u32,
}

fn input_err(e: anyhow::Error) -> Failure {
    Failure::Input(e)
}

/// The sequence folders of a split root (sorted), or None when `dir` is not one.
fn split_root_sequences(dir: &Path) -> Option<Vec<PathBuf>> {
    let mut seqs: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir() && p.join("img1").is_dir())
        .collect();
    seqs.sort();
    (!seqs.is_empty()).then_some(seqs)
}

/// The clips of the inputs, in order.
fn gather(a: &RunArgs) -> Result<Vec<Clip>, Failure> {
    let mut clips = Vec::new();
    let mut position = 0usize;
    let mut input_folders = std::collections::BTreeSet::new();
    for input in &a.inputs {
        let folder = input
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        if a.overlay.is_some() && a.independent && !input_folders.insert(folder.clone()) {
            return Err(input_err(anyhow::anyhow!(
                "two inputs are folders named {folder}: their overlays would mix; run them apart"
            )));
        }
        if is_video(input) {
            if a.independent {
                return Err(input_err(anyhow::anyhow!(
                    "{}: a video is a clip; --independent is for folders of unrelated images",
                    input.display()
                )));
            }
            position += 1;
            let (name, number) = sequence_of(input, position);
            let stem = input
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| name.clone());
            clips.push(Clip {
                input: input.clone(),
                folder: stem,
                source: Source::Video(input.clone()),
                name,
                number,
            });
            continue;
        }
        let single = input.is_dir() && !input.join("img1").is_dir();
        if let Some(seqs) = single.then(|| split_root_sequences(input)).flatten() {
            for s in seqs {
                position += 1;
                let frames = list_frames(&s).map_err(|e| input_err(e.into()))?;
                let (name, number) = sequence_of(&s, position);
                let folder = s
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_else(|| name.clone());
                clips.push(Clip {
                    input: s,
                    folder,
                    source: Source::Frames(frames),
                    name,
                    number,
                });
            }
            continue;
        }
        let frames = list_frames(input).map_err(|e| input_err(e.into()))?;
        if a.independent {
            for f in frames {
                position += 1;
                clips.push(Clip {
                    input: input.clone(),
                    folder: folder.clone(),
                    source: Source::Frames(vec![f]),
                    name: format!("SNGS-{position:03}"),
                    number: position as u32,
                });
            }
        } else {
            position += 1;
            let (name, number) = sequence_of(input, position);
            clips.push(Clip {
                input: input.clone(),
                folder,
                source: Source::Frames(frames),
                name,
                number,
            });
        }
    }
    if clips.is_empty() {
        return Err(input_err(anyhow::anyhow!("no clip in the inputs")));
    }
    if let Some(c) = clips.iter().find(|c| c.number > 999) {
        return Err(input_err(anyhow::anyhow!(
            "{}: more than 999 clips in one run (image ids hold a 3-digit sequence number); split the inputs",
            c.input.display()
        )));
    }
    let mut names = std::collections::BTreeSet::new();
    let mut folders = std::collections::BTreeSet::new();
    for c in &clips {
        if !names.insert(c.name.clone()) {
            return Err(input_err(anyhow::anyhow!(
                "two inputs are sequence {}; give each clip its own name",
                c.name
            )));
        }
        let by_folder = a.overlay.is_some() || a.format.mot();
        if by_folder && !a.independent && !folders.insert(c.folder.clone()) {
            return Err(input_err(anyhow::anyhow!(
                "two inputs are folders named {}: their overlays or MOT files would mix; run them apart",
                c.folder
            )));
        }
    }
    Ok(clips)
}

/// Decodes a video into JPEG frames in `dir` with ffmpeg; a clear error when ffmpeg is not
/// installed or fails.
fn decode_video(video: &Path, dir: &Path) -> Result<Vec<PathBuf>, Failure> {
    // Frames of an earlier decode under the same name must not join this clip.
    if dir.exists() {
        std::fs::remove_dir_all(dir)
            .map_err(|e| input_err(anyhow::anyhow!("cannot clear {}: {e}", dir.display())))?;
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| input_err(anyhow::anyhow!("cannot create {}: {e}", dir.display())))?;
    let out = std::process::Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-i"])
        .arg(video)
        .args(["-q:v", "2"])
        .arg(dir.join("%06d.jpg"))
        .output();
    match out {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(input_err(anyhow::anyhow!(
            "{}: video input needs ffmpeg, which is not installed (apt install ffmpeg), or give a folder of frames",
            video.display()
        ))),
        Err(e) => Err(input_err(anyhow::anyhow!("{}: cannot run ffmpeg: {e}", video.display()))),
        Ok(o) if !o.status.success() => Err(input_err(anyhow::anyhow!(
            "{}: ffmpeg failed: {}",
            video.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        ))),
        Ok(_) => list_frames(dir).map_err(|e| input_err(e.into())),
    }
}

/// Summary file of a clip.
pub fn summary_path(out: &Path, split: Split, tracker: &str, name: &str) -> PathBuf {
    out.join("summary")
        .join(format!("{}-{tracker}", split.as_str()))
        .join(format!("{name}.json"))
}

/// The settings a clip's predictions depend on: a finished clip is skipped only when they are
/// the same.
fn settings_json(a: &RunArgs, oracles: &Oracles) -> serde_json::Value {
    serde_json::json!({
        "oracles": oracles.to_string(),
        "fps": a.fps,
        "display_aspect": a.display_aspect,
        "independent": a.independent,
        "format": format!("{:?}", a.format).to_ascii_lowercase(),
    })
}

/// The name of a clip's MOT file (without `.txt`).
fn mot_name(a: &RunArgs, c: &Clip) -> String {
    if a.independent || c.folder.is_empty() {
        c.name.clone()
    } else {
        c.folder.clone()
    }
}

/// True when the clip's predictions and summary exist, were made with the same settings, and
/// the asked-for render exists.
fn finished(a: &RunArgs, split: Split, oracles: &Oracles, c: &Clip) -> bool {
    let name = &c.name;
    let summary = summary_path(&a.out, split, &a.tracker, name);
    let same = std::fs::read_to_string(&summary)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v["settings"] == settings_json(a, oracles));
    same && (!a.format.gsr() || prediction_path(&a.out, split, &a.tracker, name).is_file())
        && (!a.format.mot() || mot_path(&a.out, split, &a.tracker, &mot_name(a, c)).is_file())
        && a.render
            .as_ref()
            .is_none_or(|d| d.join(format!("{name}.gif")).is_file())
}

fn summary_json(
    clip_input: &Path,
    name: &str,
    r: &ClipRun,
    predictions: usize,
    settings: serde_json::Value,
) -> serde_json::Value {
    let count = |role: Role| {
        r.tracks
            .iter()
            .filter(|t| t.attributes.role == role)
            .count()
    };
    let t = r.times;
    let total = t.calibration_s + t.detection_s + t.tracking_s + t.identification_s;
    serde_json::json!({
        "sequence": name,
        "input": clip_input.display().to_string(),
        "frames": r.frames,
        "calibrated_frames": r.calibrated,
        "frames_without_camera": r
            .uncalibrated
            .iter()
            .map(|(frame, reason)| serde_json::json!({"frame": frame, "reason": reason}))
            .collect::<Vec<_>>(),
        "detections": r.detections,
        "tracks": r.tracks.len(),
        "tracks_by_role": {
            "player": count(Role::Player),
            "goalkeeper": count(Role::Goalkeeper),
            "referee": count(Role::Referee),
            "other": count(Role::Other),
        },
        "tracks_with_number": r.tracks.iter().filter(|t| t.attributes.jersey.is_some()).count(),
        "predictions": predictions,
        "settings": settings,
        "time_s": {
            "calibration": t.calibration_s,
            "detection": t.detection_s,
            "tracking": t.tracking_s,
            "identification": t.identification_s,
            "total": total,
        },
        "frames_per_s": if total > 0.0 { r.frames as f64 / total } else { 0.0 },
    })
}

/// Runs the given arguments; returns the number of clips run (finished ones skipped).
pub fn run_args(a: &RunArgs) -> Result<usize, Failure> {
    let split: Split = a
        .split
        .parse()
        .map_err(|e: String| input_err(anyhow::anyhow!(e)))?;
    if !(a.fps.is_finite() && a.fps > 0.0) {
        return Err(input_err(anyhow::anyhow!(
            "--fps must be positive, got {}",
            a.fps
        )));
    }
    if a.render_step == 0 {
        return Err(input_err(anyhow::anyhow!(
            "--render-step must be at least 1"
        )));
    }
    let oracles: Oracles = a
        .oracle
        .parse()
        .map_err(|e: String| input_err(anyhow::anyhow!("--oracle: {e}")))?;
    let mut params = RunParams::at_fps(a.fps);
    params.oracles = oracles;
    params.frames = FrameOptions {
        display_aspect: a.display_aspect,
        independent: false,
    };
    if a.independent {
        if oracles.any() {
            return Err(input_err(anyhow::anyhow!(
                "--independent runs single images, which have no sequence ground truth for --oracle"
            )));
        }
        // One-frame clips: no offline linking or short-track removal.
        params.track.offline_enabled = false;
    }
    let clips = gather(a)?;
    // Frames asked for as PNG must be in every clip of frames (videos are checked once decoded).
    for c in &clips {
        if let Source::Frames(f) = &c.source {
            if let Some(bad) = a
                .render_frames
                .iter()
                .find(|&&k| k == 0 || k as usize > f.len())
            {
                return Err(input_err(anyhow::anyhow!(
                    "--render-frames: frame {bad} is not in {} (1..={})",
                    c.name,
                    f.len()
                )));
            }
        }
    }
    let todo: Vec<&Clip> = clips
        .iter()
        .filter(|c| a.force || !finished(a, split, &oracles, c))
        .collect();
    for c in clips
        .iter()
        .filter(|c| !todo.iter().any(|t| t.name == c.name))
    {
        if !a.silent {
            println!("{}: done already (--force runs it again)", c.name);
        }
    }
    // One bar over all clips: twice the frames (calibration pass, detection pass).
    let total: u64 = todo
        .iter()
        .map(|c| match &c.source {
            Source::Frames(f) => 2 * f.len() as u64,
            Source::Video(_) => 0,
        })
        .sum();
    let bar = frame_bar(a.quiet, total, "gsr run");
    let results: Vec<Result<(), Failure>> = todo
        .par_iter()
        .map(|c| run_one(c, a, split, &params, &bar))
        .collect();
    bar.finish_and_clear();
    results.into_iter().collect::<Result<Vec<()>, Failure>>()?;
    Ok(todo.len())
}

fn run_one(
    c: &Clip,
    a: &RunArgs,
    split: Split,
    params: &RunParams,
    bar: &indicatif::ProgressBar,
) -> Result<(), Failure> {
    let oracles = params.oracles;
    let video_dir = a.out.join(".frames").join(&c.name);
    // Removes the decoded frames of a video on every way out of this function.
    struct Cleanup<'a>(Option<&'a Path>);
    impl Drop for Cleanup<'_> {
        fn drop(&mut self) {
            if let Some(d) = self.0 {
                let _ = std::fs::remove_dir_all(d);
            }
        }
    }
    let _cleanup = Cleanup(matches!(c.source, Source::Video(_)).then_some(video_dir.as_path()));
    let frames = match &c.source {
        Source::Frames(f) => f.clone(),
        Source::Video(v) => {
            if oracles.any() {
                return Err(input_err(anyhow::anyhow!(
                    "{}: --oracle needs a sequence folder with {LABELS_FILE}, not a video",
                    v.display()
                )));
            }
            let f = decode_video(v, &video_dir)?;
            if let Some(bad) = a
                .render_frames
                .iter()
                .find(|&&k| k == 0 || k as usize > f.len())
            {
                return Err(input_err(anyhow::anyhow!(
                    "--render-frames: frame {bad} is not in {} (1..={})",
                    c.name,
                    f.len()
                )));
            }
            bar.inc_length(2 * f.len() as u64);
            f
        }
    };
    // Ground truth: needed by the oracles, and drawn faint by --render when there is one.
    let labels_file = c.input.join(LABELS_FILE);
    let wanted = oracles.any() || a.render.is_some();
    let gt = if wanted && labels_file.is_file() && !a.independent {
        let labels = read_labels(&labels_file).map_err(|e| input_err(e.into()))?;
        Some(GroundTruth::from_labels(&labels, frames.len()))
    } else if oracles.any() {
        return Err(input_err(anyhow::anyhow!(
            "--oracle {oracles} needs ground truth, but {} does not exist",
            labels_file.display()
        )));
    } else {
        None
    };
    let last = AtomicU64::new(0);
    let result = run_clip(
        &frames,
        gt.as_ref().filter(|_| oracles.any()),
        params,
        &|n| {
            let prev = last.fetch_max(n, Ordering::Relaxed);
            if n > prev {
                bar.inc(n - prev);
            }
        },
    )
    .map_err(|e| input_err(e.into()))?;
    let state = GameState::from_tracks(&result.tracks);
    let records = game_state_records(&state, split, c.number);
    let mut written = Vec::new();
    if a.format.gsr() {
        let out = prediction_path(&a.out, split, &a.tracker, &c.name);
        write_predictions(&out, &records).map_err(|e| input_err(e.into()))?;
        written.push(out);
    }
    if a.format.mot() {
        let out = mot_path(&a.out, split, &a.tracker, &mot_name(a, c));
        write_mot(&out, &mot_rows(&state)).map_err(|e| input_err(e.into()))?;
        written.push(out);
    }
    if let Some(dir) = &a.overlay {
        write_overlays(&frames, &dir.join(&c.folder), &|f| {
            frame_boxes(&result.tracks, f)
        })?;
    }
    let mut rendered = Vec::new();
    if let Some(dir) = &a.render {
        let opts = RenderOptions {
            step: a.render_step,
            pngs: a.render_frames.clone(),
            fps: a.fps,
            height_px: 360,
        };
        rendered = render_clip(&frames, &result.tracks, gt.as_ref(), dir, &c.name, &opts)?;
    }
    let summary = summary_json(
        &c.input,
        &c.name,
        &result,
        records.len(),
        settings_json(a, &oracles),
    );
    let summary_file = summary_path(&a.out, split, &a.tracker, &c.name);
    let text = serde_json::to_string_pretty(&summary).map_err(|e| Failure::Internal(e.into()))?;
    write_atomic(&summary_file, text.as_bytes()).map_err(|e| input_err(e.into()))?;
    let count = |r: Role| {
        result
            .tracks
            .iter()
            .filter(|t| t.attributes.role == r)
            .count()
    };
    let numbered = result
        .tracks
        .iter()
        .filter(|t| t.attributes.jersey.is_some())
        .count();
    let t = result.times;
    let mut line = format!(
        "{}: {} frames ({} calibrated), {} detections, {} tracks ({} players, {} goalkeepers, {} referees, {} other; {numbered} with a number), {} predictions -> {}\n  time: calibration {:.2} s, detection {:.2} s, tracking {:.2} s, identification {:.2} s{}",
        c.name,
        result.frames,
        result.calibrated,
        result.detections,
        result.tracks.len(),
        count(Role::Player),
        count(Role::Goalkeeper),
        count(Role::Referee),
        count(Role::Other),
        records.len(),
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        t.calibration_s,
        t.detection_s,
        t.tracking_s,
        t.identification_s,
        if oracles.any() {
            format!(" (oracles: {oracles})")
        } else {
            String::new()
        }
    );
    if !result.uncalibrated.is_empty() {
        // The reasons that stop a frame from having any camera, not the fit figures.
        let mut why: std::collections::BTreeMap<&str, usize> = Default::default();
        for (_, r) in &result.uncalibrated {
            *why.entry(r.split(" (").next().unwrap_or(r)).or_default() += 1;
        }
        let list: Vec<String> = why.iter().map(|(r, n)| format!("{n} x {r}")).collect();
        line.push_str(&format!(
            "\n  {} frames without a camera: {} (frame by frame in the summary)",
            result.uncalibrated.len(),
            list.join("; ")
        ));
    }
    for r in &rendered {
        line.push_str(&format!("\n  rendered {}", r.display()));
    }
    if !a.silent {
        bar.suspend(|| println!("{line}"));
    }
    Ok(())
}

pub fn run(a: RunArgs) -> Result<(), Failure> {
    run_args(&a).map(|_| ())
}
