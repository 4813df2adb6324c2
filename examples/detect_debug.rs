//! Tuning aid: runs the detector on a synthetic SoccerNet sequence with its ground-truth
//! cameras (or none) and prints precision / recall / F1 at IoU 0.5, with the misses and false
//! detections described by their size against the expected height.
//!
//!     cargo run --release --example detect_debug -- SEQ_DIR [STEP] [--no-camera]

use std::collections::BTreeMap;
use std::path::PathBuf;

use gsr::dataset::{read_frame, read_labels};
use gsr::detect::{ClipDetector, DetectParams};
use gsr::field::{GrassModel, GrassParams};
use gsr::geom::ImageBox;
use gsr::state::Role;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seq = PathBuf::from(&args[1]);
    let step: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let no_cam = args.iter().any(|a| a == "--no-camera");
    let labels = read_labels(&seq.join("Labels-GameState.json")).expect("labels");
    let cams: BTreeMap<&str, _> = labels
        .cameras
        .iter()
        .map(|c| (c.image_id.as_str(), c.parameters.clone()))
        .collect();
    let mut gt: BTreeMap<&str, Vec<ImageBox>> = BTreeMap::new();
    for p in &labels.persons {
        if p.attributes.role == Role::Ball {
            continue;
        }
        if let Some(b) = &p.bbox_image {
            gt.entry(p.image_id.as_str()).or_default().push(b.to_box());
        }
    }
    let imgs: Vec<_> = labels.images.iter().step_by(step).collect();
    let frames: Vec<image::RgbImage> = imgs
        .iter()
        .take(9)
        .map(|i| read_frame(&seq.join("img1").join(&i.file_name)).unwrap())
        .collect();
    let refs: Vec<&image::RgbImage> = frames.iter().collect();
    let grass = GrassModel::fit(&refs, &GrassParams::default()).unwrap();
    let mut params = DetectParams::default();
    if let Some(v) = std::env::var("GSR_MIN_SCORE")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.min_score = v;
    }
    let det = ClipDetector::new(grass, params);
    let (mut tp, mut fp, mut fn_) = (0, 0, 0);
    let mut fn_overlap = 0;
    let mut ious = Vec::new();
    let t0 = std::time::Instant::now();
    for info in &imgs {
        let img = read_frame(&seq.join("img1").join(&info.file_name)).unwrap();
        let cam = if no_cam {
            None
        } else {
            cams.get(info.image_id.as_str())
        };
        let dets = det.detect(&img, cam);
        let g = gt.get(info.image_id.as_str()).cloned().unwrap_or_default();
        if let Some(dir) = std::env::var_os("DETECT_OVERLAY") {
            let mut o = img.clone();
            let rect = |o: &mut image::RgbImage, b: &ImageBox, c: image::Rgb<u8>| {
                let (x0, y0, x1, y1) = (b.x_px, b.y_px, b.x_px + b.w_px, b.y_px + b.h_px);
                for (a, bb) in [
                    ([x0, y0], [x1, y0]),
                    ([x1, y0], [x1, y1]),
                    ([x1, y1], [x0, y1]),
                    ([x0, y1], [x0, y0]),
                ] {
                    gsr::render::overlay::draw_line(o, a, bb, 1.0, c);
                }
            };
            for b in &g {
                rect(&mut o, b, image::Rgb([0, 255, 0]));
            }
            for d in &dets {
                rect(&mut o, &d.image_box, image::Rgb([255, 0, 0]));
            }
            let path = std::path::Path::new(&dir).join(info.file_name.replace(".jpg", ".png"));
            o.save(path).unwrap();
        }
        let mut used = vec![false; dets.len()];
        let mut matched_gt = vec![false; g.len()];
        // Greedy by IoU.
        let mut pairs = Vec::new();
        for (i, gb) in g.iter().enumerate() {
            for (j, d) in dets.iter().enumerate() {
                let iou = gb.iou(&d.image_box);
                if iou >= 0.5 {
                    pairs.push((iou, i, j));
                }
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (iou, i, j) in pairs {
            if !matched_gt[i] && !used[j] {
                matched_gt[i] = true;
                used[j] = true;
                tp += 1;
                ious.push(iou);
            }
        }
        for (i, gb) in g.iter().enumerate() {
            if !matched_gt[i] {
                fn_ += 1;
                let overlapped = g
                    .iter()
                    .enumerate()
                    .any(|(k, o)| k != i && o.iou(gb) > 0.05);
                if overlapped {
                    fn_overlap += 1;
                }
                let best = dets
                    .iter()
                    .map(|d| (gb.iou(&d.image_box), d))
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                let e = cam.and_then(|_| {
                    gsr::detect::HeightPrior::from_camera(
                        cam.unwrap(),
                        img.width(),
                        img.height(),
                        1.85,
                    )
                    .height_px(gb.x_px + gb.w_px / 2.0, gb.y_px + gb.h_px)
                });
                if args.iter().any(|a| a == "-v") {
                    println!(
                        "FN {} gt {:.0},{:.0} {:.0}x{:.0} exp {:?} best {:?}",
                        info.file_name,
                        gb.x_px,
                        gb.y_px,
                        gb.w_px,
                        gb.h_px,
                        e.map(|e| e.round()),
                        best.map(|(iou, d)| (
                            (iou * 100.0).round(),
                            d.image_box.x_px.round(),
                            d.image_box.y_px.round(),
                            d.image_box.w_px.round(),
                            d.image_box.h_px.round()
                        ))
                    );
                }
            }
        }
        for (j, d) in dets.iter().enumerate() {
            if !used[j] {
                fp += 1;
                if args.iter().any(|a| a == "-v") {
                    let b = d.image_box;
                    println!(
                        "FP {} {:.0},{:.0} {:.0}x{:.0} score {:.2} exp {:?}",
                        info.file_name,
                        b.x_px,
                        b.y_px,
                        b.w_px,
                        b.h_px,
                        d.score,
                        d.expected_height_px.map(|e| e.round())
                    );
                }
            }
        }
    }
    let el = t0.elapsed().as_secs_f64();
    let p = tp as f64 / (tp + fp).max(1) as f64;
    let r = tp as f64 / (tp + fn_).max(1) as f64;
    let miou = ious.iter().sum::<f64>() / ious.len().max(1) as f64;
    println!("misses overlapping another athlete: {fn_overlap} of {fn_}");
    println!(
        "frames {} tp {tp} fp {fp} fn {fn_} P {:.3} R {:.3} F1 {:.3} mIoU {:.3} ({:.1} ms/frame incl. decode)",
        imgs.len(),
        p,
        r,
        2.0 * p * r / (p + r).max(1e-9),
        miou,
        1000.0 * el / imgs.len() as f64
    );
}
