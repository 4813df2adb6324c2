//! `gsr realism`: the same figures on rendered clips and on real frames, side by side.

use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::json;

use super::Failure;
use gsr::dataset::{read_labels, write_atomic, LABELS_FILE};
use gsr::eval::realism::{blockiness, crowded_share, image_stats, ImageStats, Spread};
use gsr::pitch::PitchClass;
use gsr::state::Role;

#[derive(Args, Debug)]
pub struct RealismArgs {
    /// Rendered sequence folders (SNGS-XXX with img1/ and Labels-GameState.json).
    #[arg(long, num_args = 1.., required = true)]
    synth: Vec<PathBuf>,
    /// The real-footage folder (../shared/realdata).
    #[arg(long, default_value = "../shared/realdata")]
    real: PathBuf,
    /// Frames measured per rendered sequence (evenly spaced).
    #[arg(long, default_value_t = 25)]
    frames_per_seq: usize,
    /// Also write the figures as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
}

#[derive(Default)]
struct Sample {
    images: Vec<ImageStats>,
    athlete_height_px: Vec<f64>,
    classes_per_frame: Vec<f64>,
    /// JPEG blockiness of each stored image.
    blockiness: Vec<f64>,
    /// Athlete boxes (x, y, w, h px) of each annotated frame.
    boxes_per_frame: Vec<Vec<[f64; 4]>>,
    sources: Vec<String>,
}

fn load(path: &Path) -> Result<image::RgbImage, Failure> {
    image::open(path)
        .map(|i| i.to_rgb8())
        .map_err(|e| Failure::Input(anyhow::anyhow!("{}: {e}", path.display())))
}

fn files_with(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    v.retain(|p| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e.to_ascii_lowercase().as_str()))
    });
    v.sort();
    v
}

fn synth_sample(dirs: &[PathBuf], per_seq: usize) -> Result<Sample, Failure> {
    let mut s = Sample::default();
    for dir in dirs {
        let labels = read_labels(&dir.join(LABELS_FILE)).map_err(|e| Failure::Input(e.into()))?;
        let n = labels.images.len();
        let step = (n / per_seq.max(1)).max(1);
        for img in labels.images.iter().step_by(step) {
            let im = load(&dir.join(&labels.info.im_dir).join(&img.file_name))?;
            if let Some(st) = image_stats(&im) {
                s.images.push(st);
            }
            s.blockiness.extend(blockiness(&im));
        }
        let mut boxes: std::collections::BTreeMap<&str, Vec<[f64; 4]>> = labels
            .images
            .iter()
            .map(|i| (i.image_id.as_str(), Vec::new()))
            .collect();
        let height_of: std::collections::HashMap<&str, u32> = labels
            .images
            .iter()
            .map(|i| (i.image_id.as_str(), i.height))
            .collect();
        for p in &labels.persons {
            if matches!(
                p.attributes.role,
                Role::Player | Role::Goalkeeper | Role::Referee
            ) {
                if let (Some(b), Some(h)) = (p.bbox_image, height_of.get(p.image_id.as_str())) {
                    s.athlete_height_px.push(b.h * 1080.0 / *h as f64);
                    if let Some(v) = boxes.get_mut(p.image_id.as_str()) {
                        v.push([b.x, b.y, b.w, b.h]);
                    }
                }
            }
        }
        s.boxes_per_frame.extend(boxes.into_values());
        for p in &labels.pitches {
            s.classes_per_frame.push(p.lines.len() as f64);
        }
        s.sources.push(dir.display().to_string());
    }
    Ok(s)
}

fn real_sample(root: &Path) -> Result<Sample, Failure> {
    let mut s = Sample::default();
    let mut images: Vec<(PathBuf, bool)> = Vec::new();
    for p in files_with(&root.join("broadcast"), &["png", "jpg", "jpeg"]) {
        images.push((p, false));
    }
    images.push((root.join("wc14/16.jpg"), false));
    for p in files_with(&root.join("dfl/boxes/images"), &["jpg", "png"]) {
        // Stored as 1920x1080 frames stretched to 1280x1280: measured back at 16:9.
        images.push((p, true));
    }
    for (p, unstretch) in &images {
        let mut im = load(p)?;
        // Block artefacts are measured on the stored pixels, where the 8 x 8 grid lies.
        s.blockiness.extend(blockiness(&im));
        if *unstretch {
            im = image::imageops::resize(&im, 1920, 1080, image::imageops::FilterType::Triangle);
        }
        if let Some(st) = image_stats(&im) {
            s.images.push(st);
        }
    }
    s.sources.push(format!(
        "{} frames: broadcast/, wc14/16.jpg, dfl/boxes/images/",
        images.len()
    ));
    // Athlete heights: DFL boxes (classes 1 goalkeeper, 2 player, 3 referee), 1080-row frames.
    for p in files_with(&root.join("dfl/boxes/labels"), &["txt"]) {
        let text = std::fs::read_to_string(&p)
            .map_err(|e| Failure::Input(anyhow::anyhow!("{}: {e}", p.display())))?;
        // Normalised boxes: overlap is the same in any pixel scale.
        let mut frame = Vec::new();
        for line in text.lines() {
            let f: Vec<f64> = line
                .split_whitespace()
                .filter_map(|t| t.parse().ok())
                .collect();
            if f.len() == 5 && (1.0..=3.0).contains(&f[0]) {
                s.athlete_height_px.push(f[4] * 1080.0);
                frame.push([(f[1] - f[3] / 2.0), (f[2] - f[4] / 2.0), f[3], f[4]]);
            }
        }
        s.boxes_per_frame.push(frame);
    }
    s.sources
        .push("athlete heights: dfl/boxes/labels (players, goalkeepers, referees)".into());
    // Marking classes per frame: the SoccerNet 2022 calibration annotations.
    let lines = files_with(&root.join("sn22_lines"), &["json"]);
    for p in &lines {
        let v: serde_json::Value = serde_json::from_slice(
            &std::fs::read(p)
                .map_err(|e| Failure::Input(anyhow::anyhow!("{}: {e}", p.display())))?,
        )
        .map_err(|e| Failure::Input(anyhow::anyhow!("{}: {e}", p.display())))?;
        let n = v
            .as_object()
            .map(|o| o.keys().filter(|k| k.parse::<PitchClass>().is_ok()).count())
            .unwrap_or(0);
        s.classes_per_frame.push(n as f64);
    }
    s.sources.push(format!(
        "marking classes: sn22_lines ({} frames)",
        lines.len()
    ));
    Ok(s)
}

fn rows(s: &Sample) -> Vec<(&'static str, Option<Spread>)> {
    let of = |f: fn(&ImageStats) -> f64| Spread::of(&s.images.iter().map(f).collect::<Vec<_>>());
    // Figures that are optional per image, and single shares (no spread) of n items.
    let of_some = |f: fn(&ImageStats) -> Option<f64>| {
        Spread::of(&s.images.iter().filter_map(f).collect::<Vec<_>>())
    };
    let share = |n: usize, v: f64| Spread {
        n,
        median: v,
        q1: v,
        q3: v,
    };
    let few = (!s.classes_per_frame.is_empty()).then(|| {
        let n = s.classes_per_frame.len();
        share(
            n,
            s.classes_per_frame.iter().filter(|c| **c <= 3.0).count() as f64 / n as f64,
        )
    });
    vec![
        ("grass hue (deg)", of(|i| i.grass_hue_deg)),
        ("grass saturation", of(|i| i.grass_saturation)),
        ("grass value", of(|i| i.grass_value)),
        ("grass value IQR in a frame", of(|i| i.grass_value_iqr)),
        ("grass share of the frame", of(|i| i.grass_fraction)),
        (
            "line width (px, 1080 rows)",
            of_some(|i| i.line_width_px_1080),
        ),
        (
            "athlete height (px, 1080 rows)",
            Spread::of(&s.athlete_height_px),
        ),
        (
            "marking classes visible per frame",
            Spread::of(&s.classes_per_frame),
        ),
        ("share of frames with <= 3 classes", few),
        (
            "line edge 10-90% rise (px, 1080 rows; blur)",
            of_some(|i| i.edge_spread_px_1080),
        ),
        (
            "line contrast (peak minus grass, HSV value)",
            of_some(|i| i.line_contrast),
        ),
        ("JPEG blockiness (1 = none)", Spread::of(&s.blockiness)),
        (
            "athletes whose box overlaps another's",
            crowded_share(&s.boxes_per_frame)
                .map(|c| share(s.boxes_per_frame.iter().map(Vec::len).sum(), c)),
        ),
    ]
}

pub fn run(a: RealismArgs) -> Result<(), Failure> {
    let synth = synth_sample(&a.synth, a.frames_per_seq)?;
    let real = real_sample(&a.real)?;
    let (rs, rr) = (rows(&synth), rows(&real));
    println!("| figure | rendered: median [q1, q3] (n) | real: median [q1, q3] (n) |");
    println!("|---|---|---|");
    let cell = |x: &Option<Spread>| x.map(|s| s.to_string()).unwrap_or_else(|| "n/a".into());
    for ((name, s), (_, r)) in rs.iter().zip(&rr) {
        println!("| {name} | {} | {} |", cell(s), cell(r));
    }
    println!();
    println!("rendered: {}", synth.sources.join(", "));
    println!("real: {}", real.sources.join("; "));
    if let Some(path) = &a.json {
        let side =
            |v: &[(&str, Option<Spread>)]| {
                serde_json::Value::Object(
                    v.iter()
                        .map(|(k, s)| {
                            (
                            k.to_string(),
                            s.map(|s| json!({"n": s.n, "median": s.median, "q1": s.q1, "q3": s.q3}))
                                .unwrap_or(serde_json::Value::Null),
                        )
                        })
                        .collect(),
                )
            };
        let doc = json!({"rendered": side(&rs), "real": side(&rr), "rendered_sources": synth.sources, "real_sources": real.sources});
        write_atomic(
            path,
            serde_json::to_string_pretty(&doc).expect("json").as_bytes(),
        )
        .map_err(|e| Failure::Internal(e.into()))?;
    }
    Ok(())
}
