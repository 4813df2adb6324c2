//! Tuning aid: one frame of a synthetic SoccerNet sequence with its labelled athletes (green,
//! the ball left out) and the detections of a `gsr detect --out` folder (red) drawn on it;
//! labelled athletes no detection matches at IoU 0.5 are drawn yellow, unmatched detections
//! magenta. Optionally crops to a region.
//!
//!     cargo run --release --example gt_overlay -- SEQ_DIR PRED_DIR FRAME OUT.png \
//!         [x0 y0 x1 y1 [ZOOM]]
//!     cargo run --release --example gt_overlay -- IMAGE YOLO_LABELS DETECTIONS OUT.png [...]

use std::path::{Path, PathBuf};

use gsr::dataset::{read_detection_file, read_labels};
use gsr::geom::ImageBox;
use gsr::render::overlay::draw_box;
use gsr::state::Role;
use image::Rgb;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a[1].ends_with(".jpg") || a[1].ends_with(".png") {
        // IMAGE YOLO_LABELS DETECTIONS_JSON OUT [crop]: a real frame with YOLO labels.
        let img = image::open(&a[1]).expect("image").to_rgb8();
        let gt: Vec<ImageBox> =
            gsr::dataset::read_yolo_labels(Path::new(&a[2]), img.width(), img.height())
                .expect("labels")
                .iter()
                .filter(|b| b.class != 0)
                .map(|b| b.image_box)
                .collect();
        let det = read_detection_file(Path::new(&a[3])).expect("detections");
        let dets: Vec<ImageBox> = det.detections.iter().map(|d| d.image_box()).collect();
        draw(img, &gt, &dets, &a[4..]);
        return;
    }
    let seq = PathBuf::from(&a[1]);
    let pred = PathBuf::from(&a[2]);
    let frame: u32 = a[3].parse().expect("frame");
    let labels = read_labels(&seq.join("Labels-GameState.json")).expect("labels");
    let info = labels
        .images
        .iter()
        .find(|i| i.file_name == format!("{frame:06}.jpg"))
        .expect("frame");
    let gt: Vec<ImageBox> = labels
        .persons
        .iter()
        .filter(|p| p.image_id == info.image_id && p.attributes.role != Role::Ball)
        .filter_map(|p| p.bbox_image.map(|b| b.to_box()))
        .collect();
    let det = read_detection_file(&pred.join(format!("{frame:06}.json"))).expect("detections");
    let dets: Vec<ImageBox> = det.detections.iter().map(|d| d.image_box()).collect();
    let img = image::open(seq.join("img1").join(&info.file_name))
        .expect("image")
        .to_rgb8();
    draw(img, &gt, &dets, &a[4..]);
}

/// Draws and saves: `rest` is OUT [x0 y0 x1 y1 [ZOOM]].
fn draw(mut img: image::RgbImage, gt: &[ImageBox], dets: &[ImageBox], rest: &[String]) {
    let hit = |b: &ImageBox, others: &[ImageBox]| others.iter().any(|o| b.iou(o) >= 0.5);
    for b in gt {
        let c = if hit(b, dets) {
            Rgb([0, 255, 0])
        } else {
            Rgb([255, 255, 0])
        };
        draw_box(&mut img, b, 1.0, c);
    }
    for b in dets {
        let c = if hit(b, gt) {
            Rgb([255, 0, 0])
        } else {
            Rgb([255, 0, 255])
        };
        draw_box(&mut img, b, 1.0, c);
    }
    if rest.len() >= 5 {
        let v: Vec<u32> = rest[1..5]
            .iter()
            .map(|s| s.parse().expect("crop"))
            .collect();
        img = image::imageops::crop_imm(&img, v[0], v[1], v[2] - v[0], v[3] - v[1]).to_image();
        if let Some(k) = rest.get(5).and_then(|s| s.parse::<u32>().ok()) {
            img = image::imageops::resize(
                &img,
                img.width() * k,
                img.height() * k,
                image::imageops::FilterType::Nearest,
            );
        }
    }
    img.save(&rest[0]).expect("save");
}
