//! `gsr synth`: renders a synthetic broadcast clip and writes it in the SoccerNet-GSR layout,
//! `ROOT/<split>/SNGS-XXX/img1/000001.jpg ...` and `Labels-GameState.json` with persons (boxes
//! tight around the rendered body, pitch boxes from the box bottom through the camera), pitch
//! lines (normalised polylines of every visible class, clipped to the image) and cameras.
//!
//! Ground-truth rules as in the dataset: team "left" is the team defending the goal on the left
//! of the image (x < 0, the main camera sits at y > 0); a tracklet carries its jersey number
//! when the number was readable in at least one frame of the clip, else null; referees and
//! staff carry neither team nor number.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::camera_path::camera_path;
use super::figure::{draw_text, render_athlete, render_ball, render_goal, Fonts, TextStyle};
use super::raster::{Canvas, Patch};
use super::scene::{Preset, Scene, SceneKind, SceneParams};
use super::stadium::Stadium;
use crate::dataset::{
    self, BboxImage, BboxPitch, DatasetError, ImageId, ImageInfo, JsonScalar, Labels,
    NormalizedPoint, PersonRecord, PitchAnnotation, RecordAttributes, SequenceInfo, Split,
    LABEL_SIDE_MARGIN_RATIO, LABEL_TOP_MARGIN_RATIO,
};
use crate::fonts::NumberFont;
use crate::geom::{Camera, CameraError};
use crate::pitch::PitchClass;
use crate::rng::Rng;
use crate::state::{JerseyNumber, Role};

/// What to render.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthParams {
    pub split: Split,
    /// Sequence number (folder SNGS-XXX, image ids).
    pub sequence: u32,
    pub frames: u32,
    pub fps: f64,
    pub width: u32,
    pub height: u32,
    pub seed: u64,
    pub preset: Preset,
    /// What happens (default open play).
    pub scene: SceneKind,
    /// Typeface of the shirt numbers (default: the preset's, DejaVu Sans Bold).
    pub number_font: Option<&'static NumberFont>,
    /// Two-colour (outlined) shirt numbers (default off).
    pub outlined_numbers: bool,
}

impl Default for SynthParams {
    fn default() -> Self {
        SynthParams {
            split: Split::Valid,
            sequence: 1,
            frames: 750,
            fps: 25.0,
            width: 1920,
            height: 1080,
            seed: 1,
            preset: Preset::Broadcast,
            scene: SceneKind::Open,
            number_font: None,
            outlined_numbers: false,
        }
    }
}

/// Why a clip could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error("{file}: JPEG encoding failed: {message}")]
    Jpeg { file: PathBuf, message: String },
    #[error("invalid size {width}x{height}: both sides must be between 64 and 8192 pixels")]
    Size { width: u32, height: u32 },
    #[error("--frames must be at least 1 and --fps positive")]
    Timing,
    #[error("camera: {0}")]
    Camera(#[from] CameraError),
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipSummary {
    pub sequence_dir: PathBuf,
    pub frames: u32,
    pub person_annotations: usize,
    pub tracklets_with_jersey: usize,
    pub mean_classes_per_frame: f64,
}

/// A box in pixels as floats: (x0, y0, x1, y1).
type FloatBox = (f64, f64, f64, f64);

/// A person seen in one frame.
struct Seen {
    agent: usize,
    /// Labelled box (the body box with the labellers' margin) clipped to the image:
    /// (x0, y0, x1, y1).
    bbox: FloatBox,
    number_readable: bool,
}

struct FrameOut {
    seen: Vec<Seen>,
    ball: Option<FloatBox>,
}

/// Visible polyline points of each pitch class, normalised by the image size; classes with
/// fewer than two visible points are left out. Points every 0.5 m (0.2 m on arcs), plus the
/// points where a class leaves the image.
pub fn visible_lines(
    cam: &Camera,
    width: u32,
    height: u32,
) -> BTreeMap<PitchClass, Vec<NormalizedPoint>> {
    let (w, h) = (width as f64, height as f64);
    let inside = |x: f64, y: f64| x >= 0.0 && y >= 0.0 && x <= w - 1.0 && y <= h - 1.0;
    let mut out = BTreeMap::new();
    for class in PitchClass::ALL {
        let spacing = if class.is_arc() { 0.2 } else { 0.5 };
        let pts: Vec<Option<(f64, f64)>> = class
            .sample(spacing)
            .into_iter()
            .map(|p| cam.project_in_view(p).map(|q| (q.x_px, q.y_px)))
            .collect();
        let mut kept: Vec<(f64, f64)> = Vec::new();
        for i in 0..pts.len() {
            let Some(p) = pts[i] else { continue };
            if inside(p.0, p.1) {
                kept.push(p);
                continue;
            }
            // The image border between an inside neighbour and this outside point.
            for j in [i.wrapping_sub(1), i + 1] {
                if let Some(Some(q)) = pts.get(j) {
                    if inside(q.0, q.1) {
                        let mut t_lo = 0.0;
                        let mut t_hi = 1.0;
                        for _ in 0..30 {
                            let t = 0.5 * (t_lo + t_hi);
                            let (x, y) = (q.0 + t * (p.0 - q.0), q.1 + t * (p.1 - q.1));
                            if inside(x, y) {
                                t_lo = t;
                            } else {
                                t_hi = t;
                            }
                        }
                        kept.push((q.0 + t_lo * (p.0 - q.0), q.1 + t_lo * (p.1 - q.1)));
                    }
                }
            }
        }
        if kept.len() >= 2 {
            out.insert(
                class,
                kept.into_iter()
                    .map(|(x, y)| NormalizedPoint { x: x / w, y: y / h })
                    .collect(),
            );
        }
    }
    out
}

fn intersect_area(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> f64 {
    let w = (a.2.min(b.2) - a.0.max(b.0)).max(0.0);
    let h = (a.3.min(b.3) - a.1.max(b.1)).max(0.0);
    w * h
}

/// Per-clip look of the image pipeline.
struct Look {
    jpeg_quality: u8,
    noise_sigma: f64,
    cast: [f32; 3],
    blur: f32,
    /// [`SceneParams::soft_focus_passes`].
    soft_focus_passes: u32,
}

/// Renders one frame; returns the 8-bit RGB image and what is in it.
#[allow(clippy::too_many_arguments)]
fn render_frame(
    f: usize,
    scene: &Scene,
    cam: &Camera,
    stadium: &Stadium,
    fonts: &Fonts,
    look: &Look,
    p: &SynthParams,
    exposure_s: f64,
    seed: u64,
) -> (Vec<u8>, FrameOut) {
    let (w, h) = (p.width as usize, p.height as usize);
    let mut canvas = Canvas {
        width: w,
        height: h,
        px: stadium.render(cam, w, h),
    };
    // Everything that stands on the pitch, far first.
    let mut items: Vec<(f64, Patch)> = Vec::new();
    for side in [-1.0, 1.0] {
        if let Some((patch, depth)) = render_goal(cam, side, w, h) {
            items.push((depth, patch));
        }
    }
    let mut figures = Vec::new();
    for (i, spec) in scene.agents.iter().enumerate() {
        let pose = &scene.poses[f][i];
        if let Some(mut fig) = render_athlete(cam, spec, pose, fonts, w, h, exposure_s) {
            if let Some(k) = stadium.shadow_at(pose.x_m, pose.y_m) {
                fig.patch.darken(k);
            }
            figures.push((i, fig));
        }
    }
    let mut ball_box = None;
    if let Some((patch, b, depth)) = render_ball(cam, &scene.ball[f]) {
        ball_box = Some(b);
        items.push((depth, patch));
    }
    let mut seen = Vec::new();
    // Occlusion of each figure by nearer ones.
    let boxes: Vec<(usize, FloatBox, f64)> = figures
        .iter()
        .map(|(i, fig)| {
            let b = fig.body_box;
            (
                *i,
                (b.0 as f64, b.1 as f64, b.2 as f64, b.3 as f64),
                fig.depth_m,
            )
        })
        .collect();
    for (i, fig) in figures {
        let b = (
            fig.body_box.0 as f64,
            fig.body_box.1 as f64,
            fig.body_box.2 as f64,
            fig.body_box.3 as f64,
        );
        let area = ((b.2 - b.0) * (b.3 - b.1)).max(1.0);
        let clipped = (
            b.0.max(0.0),
            b.1.max(0.0),
            b.2.min(w as f64),
            b.3.min(h as f64),
        );
        // The label, drawn as people draw it (the margin of `dataset::LABEL_TOP_MARGIN_RATIO`).
        let hb = b.3 - b.1;
        let label = (
            (b.0 - LABEL_SIDE_MARGIN_RATIO * hb).max(0.0),
            (b.1 - LABEL_TOP_MARGIN_RATIO * hb).max(0.0),
            (b.2 + LABEL_SIDE_MARGIN_RATIO * hb).min(w as f64),
            b.3.min(h as f64),
        );
        let clipped_area = ((clipped.2 - clipped.0).max(0.0)) * ((clipped.3 - clipped.1).max(0.0));
        let occluded: f64 = boxes
            .iter()
            .filter(|(j, _, d)| *j != i && *d < fig.depth_m)
            .map(|(_, o, _)| intersect_area(b, *o))
            .sum::<f64>()
            / area;
        if clipped_area >= 0.3 * area && clipped.3 - clipped.1 >= 6.0 {
            let fully_inside = clipped_area >= area - 0.5;
            seen.push(Seen {
                agent: i,
                bbox: label,
                number_readable: fig.back_number_px >= 9.0
                    && fig.back_facing >= 0.5
                    && occluded < 0.25
                    && fully_inside,
            });
        }
        items.push((fig.depth_m, fig.patch));
    }
    items.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, patch) in &items {
        canvas.composite(patch);
    }
    // Score overlay in the top-left corner.
    let scale = h as f64 / 1080.0;
    let mut overlay = Patch::new(
        0,
        0,
        (560.0 * scale) as i64 + 60,
        (110.0 * scale) as i64 + 40,
    );
    let (ox, oy, ow, oh) = (40.0 * scale, 40.0 * scale, 500.0 * scale, 56.0 * scale);
    overlay.polygon(
        &[(ox, oy), (ox + ow, oy), (ox + ow, oy + oh), (ox, oy + oh)],
        [0.05, 0.07, 0.12],
        0.85,
    );
    overlay.polygon(
        &[
            (ox, oy),
            (ox + 12.0 * scale, oy),
            (ox + 12.0 * scale, oy + oh),
            (ox, oy + oh),
        ],
        scene.kits.teams[0].shirt,
        1.0,
    );
    let minute = 12 + (seed % 70) as usize + f / (p.fps as usize * 60).max(1);
    let text = format!(
        "HOM {} - {} AWY  {:02}:{:02}",
        seed % 3,
        (seed / 3) % 3,
        minute,
        (f / p.fps as usize) % 60
    );
    draw_text(
        &mut overlay,
        &fonts.bold,
        &text,
        ox + 6.0 * scale + ow / 2.0,
        oy + oh / 2.0,
        24.0 * scale,
        1.0,
        TextStyle {
            colour: [0.95, 0.95, 0.95],
            alpha: 1.0,
            outline: None,
        },
    );
    // The lens softens the scene, not the broadcast graphics drawn over it.
    for _ in 0..look.soft_focus_passes {
        soft_focus(&mut canvas.px, w, h);
    }
    canvas.composite(&overlay);
    let img = canvas.px;
    // Camera, in one pass per row: slight blur, colour cast, sensor noise, 8-bit output.
    let sigma = look.noise_sigma / 255.0;
    let mut bytes = vec![0u8; w * h * 3];
    bytes
        .par_chunks_mut(w * 3)
        .enumerate()
        .for_each(|(y, row)| {
            // One generator per row, seeded by frame and row: deterministic under any scheduling.
            let mut rng = Rng::new(
                seed ^ (f as u64).wrapping_mul(0x2545_F491_4F6C_DD1D)
                    ^ (y as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            let (up, down) = (y.saturating_sub(1), (y + 1).min(h - 1));
            for x in 0..w {
                let (left, right) = (x.saturating_sub(1), (x + 1).min(w - 1));
                let c0 = img[y * w + x];
                let n = [
                    img[y * w + left],
                    img[y * w + right],
                    img[up * w + x],
                    img[down * w + x],
                ];
                for c in 0..3 {
                    let mean = (n[0][c] + n[1][c] + n[2][c] + n[3][c]) * 0.25;
                    let blurred = c0[c] * (1.0 - look.blur) + mean * look.blur;
                    // Sum of two uniforms: triangular noise with standard deviation sigma.
                    let noise = (rng.uniform() + rng.uniform() - 1.0) * sigma * 2.449;
                    let v = (blurred * look.cast[c]) as f64 + noise;
                    row[x * 3 + c] = (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
                }
            }
        });
    let ball = ball_box.map(|b| (b.0 as f64, b.1 as f64, b.2 as f64, b.3 as f64));
    (bytes, FrameOut { seen, ball })
}

/// One separable [1 2 1] / 4 blur pass over an image of `w` x `h` pixels (edges clamped).
fn soft_focus(px: &mut [[f32; 3]], w: usize, h: usize) {
    let mut tmp = vec![[0f32; 3]; px.len()];
    tmp.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let src = &px[y * w..(y + 1) * w];
        for x in 0..w {
            let (l, r) = (src[x.saturating_sub(1)], src[(x + 1).min(w - 1)]);
            for c in 0..3 {
                row[x][c] = 0.25 * l[c] + 0.5 * src[x][c] + 0.25 * r[c];
            }
        }
    });
    px.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let (up, down) = (y.saturating_sub(1), (y + 1).min(h - 1));
        for x in 0..w {
            for c in 0..3 {
                row[x][c] = 0.25 * tmp[up * w + x][c]
                    + 0.5 * tmp[y * w + x][c]
                    + 0.25 * tmp[down * w + x][c];
            }
        }
    });
}

fn encode_jpeg(file: &Path, rgb: &[u8], w: u32, h: u32, quality: u8) -> Result<(), SynthError> {
    let err = |message: String| SynthError::Jpeg {
        file: file.to_path_buf(),
        message,
    };
    let (w16, h16) = (
        u16::try_from(w).map_err(|_| err(format!("width {w} too large")))?,
        u16::try_from(h).map_err(|_| err(format!("height {h} too large")))?,
    );
    let mut buf = Vec::with_capacity(rgb.len() / 8);
    jpeg_encoder::Encoder::new(&mut buf, quality)
        .encode(rgb, w16, h16, jpeg_encoder::ColorType::Rgb)
        .map_err(|e| err(e.to_string()))?;
    dataset::write_atomic(file, &buf)?;
    Ok(())
}

/// Renders the clip described by `p` under `root` and writes its ground truth; `progress` is
/// called with the number of frames done.
pub fn synth_clip(
    root: &Path,
    p: &SynthParams,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ClipSummary, SynthError> {
    if !(64..=8192).contains(&p.width) || !(64..=8192).contains(&p.height) {
        return Err(SynthError::Size {
            width: p.width,
            height: p.height,
        });
    }
    if p.frames == 0 || !(p.fps > 0.0 && p.fps.is_finite()) {
        return Err(SynthError::Timing);
    }
    let mut params = SceneParams::preset(p.preset);
    if let Some(f) = p.number_font {
        params.number_font = f;
    }
    params.outlined_numbers |= p.outlined_numbers;
    let mut r = Rng::new(p.seed);
    let scene = Scene::simulate_kind(&mut r, &params, p.frames, p.fps, p.scene);
    let cameras = camera_path(&mut r, &params, &scene, p.width, p.height, p.fps);
    for c in &cameras {
        c.validate()?;
    }
    let stadium = Stadium::draw(&mut r, &params);
    let look = Look {
        jpeg_quality: params.jpeg_quality.0
            + r.below((params.jpeg_quality.1 - params.jpeg_quality.0) as usize + 1) as u8,
        noise_sigma: r.range(params.noise_sigma.0, params.noise_sigma.1),
        cast: [
            (1.0 + r.range(-params.colour_cast, params.colour_cast)) as f32,
            1.0,
            (1.0 + r.range(-params.colour_cast, params.colour_cast)) as f32,
        ],
        blur: r.range(params.optics_blur.0, params.optics_blur.1) as f32,
        soft_focus_passes: params.soft_focus_passes,
    };
    let frame_seed = r.next_u64();
    let fonts = Fonts::new();
    let exposure = if params.motion_blur { 1.0 / 50.0 } else { 0.0 };
    let seq_name = format!("SNGS-{:03}", p.sequence);
    let seq_dir = root.join(p.split.as_str()).join(&seq_name);
    let img_dir = seq_dir.join("img1");
    // Frames of an earlier, longer render into the same folder would join this clip.
    if let Ok(entries) = std::fs::read_dir(&img_dir) {
        for e in entries.flatten() {
            let path = e.path();
            let stale = path.extension().is_some_and(|x| x == "jpg")
                && path
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .and_then(|s| s.parse::<u64>().ok())
                    .is_some_and(|n| n == 0 || n > p.frames as u64);
            if stale {
                std::fs::remove_file(&path).map_err(|e| DatasetError::io(&path, e))?;
            }
        }
    }
    let done = std::sync::atomic::AtomicU64::new(0);
    let outs: Vec<FrameOut> = (0..p.frames as usize)
        .into_par_iter()
        .map(|f| -> Result<FrameOut, SynthError> {
            let (bytes, out) = render_frame(
                f,
                &scene,
                &cameras[f],
                &stadium,
                &fonts,
                &look,
                p,
                exposure,
                frame_seed,
            );
            encode_jpeg(
                &img_dir.join(format!("{:06}.jpg", f + 1)),
                &bytes,
                p.width,
                p.height,
                look.jpeg_quality,
            )?;
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            Ok(out)
        })
        .collect::<Result<_, _>>()?;

    // Jersey numbers: readable in at least one frame of the clip.
    let mut readable = vec![false; scene.agents.len()];
    for o in &outs {
        for s in &o.seen {
            readable[s.agent] |= s.number_readable;
        }
    }
    let mut images = Vec::new();
    let mut persons = Vec::new();
    let mut pitches = Vec::new();
    let mut cameras_out = Vec::new();
    let mut classes_total = 0usize;
    for (f, o) in outs.iter().enumerate() {
        let image_id = ImageId::new(p.split, p.sequence, f as u32 + 1).to_string();
        let cam = &cameras[f];
        images.push(ImageInfo {
            image_id: image_id.clone(),
            file_name: format!("{:06}.jpg", f + 1),
            width: p.width,
            height: p.height,
            is_labeled: true,
            has_labeled_person: true,
            has_labeled_pitch: true,
            has_labeled_camera: true,
            ignore_regions_x: vec![],
            ignore_regions_y: vec![],
        });
        let pitch_box = |b: (f64, f64, f64, f64)| -> Option<BboxPitch> {
            let bl = cam.pixel_to_ground(b.0, b.3)?;
            let bm = cam.pixel_to_ground(0.5 * (b.0 + b.2), b.3)?;
            let br = cam.pixel_to_ground(b.2, b.3)?;
            Some(BboxPitch {
                x_bottom_left: bl.0,
                y_bottom_left: bl.1,
                x_bottom_right: br.0,
                y_bottom_right: br.1,
                x_bottom_middle: bm.0,
                y_bottom_middle: bm.1,
            })
        };
        let mut push = |track_id: u64,
                        attributes: RecordAttributes,
                        b: (f64, f64, f64, f64),
                        category: u32| {
            let Some(bp) = pitch_box(b) else { return };
            persons.push(PersonRecord {
                id: Some(JsonScalar::from(format!(
                    "{image_id}{:03}",
                    persons.len() % 1000
                ))),
                image_id: image_id.clone(),
                track_id,
                supercategory: "object".into(),
                category_id: JsonScalar::from(category),
                attributes,
                bbox_image: Some(BboxImage::from_box(&crate::geom::ImageBox::new(
                    b.0,
                    b.1,
                    b.2 - b.0,
                    b.3 - b.1,
                ))),
                bbox_pitch: Some(bp),
                confidence: None,
            });
        };
        for s in &o.seen {
            let a = &scene.agents[s.agent];
            let jersey = match a.role {
                Role::Player | Role::Goalkeeper if readable[s.agent] => {
                    a.jersey.and_then(|j| JerseyNumber::new(j).ok())
                }
                _ => None,
            };
            let attributes = RecordAttributes {
                role: a.role,
                team: a.team(),
                jersey,
            };
            push(a.track_id, attributes, s.bbox, a.role.category_id());
        }
        if let Some(b) = o.ball {
            let clipped = (
                b.0.max(0.0),
                b.1.max(0.0),
                b.2.min(p.width as f64),
                b.3.min(p.height as f64),
            );
            if clipped.2 > clipped.0 && clipped.3 > clipped.1 {
                push(
                    10_000,
                    RecordAttributes {
                        role: Role::Ball,
                        team: None,
                        jersey: None,
                    },
                    clipped,
                    Role::Ball.category_id(),
                );
            }
        }
        let lines = visible_lines(cam, p.width, p.height);
        classes_total += lines.len();
        pitches.push(PitchAnnotation {
            id: Some(JsonScalar::from(format!("{image_id}p"))),
            image_id: image_id.clone(),
            category_id: JsonScalar::from(5u32),
            lines,
            other_lines: BTreeMap::new(),
        });
        cameras_out.push(dataset::CameraAnnotation {
            id: Some(JsonScalar::from(format!("{image_id}c"))),
            image_id,
            category_id: JsonScalar::from(6u32),
            parameters: cam.clone(),
        });
    }
    let labels = Labels {
        info: SequenceInfo {
            name: seq_name,
            im_dir: "img1".into(),
            frame_rate: p.fps,
            seq_length: p.frames,
            im_ext: ".jpg".into(),
            version: Some("gsr-synth".into()),
        },
        images,
        categories: Labels::standard_categories(),
        persons,
        pitches,
        cameras: cameras_out,
    };
    dataset::write_labels(&seq_dir.join(dataset::LABELS_FILE), &labels)?;
    Ok(ClipSummary {
        sequence_dir: seq_dir,
        frames: p.frames,
        person_annotations: labels.persons.len(),
        tracklets_with_jersey: readable.iter().filter(|x| **x).count(),
        mean_classes_per_frame: classes_total as f64 / p.frames as f64,
    })
}
