//! Tuning aid: the detector's foreground over one frame of a synthetic SoccerNet sequence,
//! with its ground-truth camera: foreground pixels tinted red, the field mask's top edge
//! yellow, labelled boxes green, detections blue, dropped candidates magenta. Optionally
//! crops to a region and zooms.
//!
//!     cargo run --release --example fg_dump -- SEQ_DIR FRAME OUT.png [x0 y0 x1 y1 [ZOOM]]

use std::path::PathBuf;

use gsr::dataset::{read_frame, read_labels};
use gsr::detect::{ClipDetector, DetectParams};
use gsr::field::{GrassModel, GrassParams};
use gsr::render::overlay::draw_box;
use gsr::state::Role;
use image::{Rgb, RgbImage};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seq = PathBuf::from(&a[1]);
    let frame: usize = a[2].parse().expect("frame number");
    let labels = read_labels(&seq.join("Labels-GameState.json")).expect("labels");
    let info = &labels.images[frame - 1];
    let cam = labels
        .cameras
        .iter()
        .find(|c| c.image_id == info.image_id)
        .map(|c| c.parameters.clone());
    let frames: Vec<RgbImage> = labels
        .images
        .iter()
        .step_by(16)
        .take(9)
        .map(|i| read_frame(&seq.join("img1").join(&i.file_name)).expect("frame"))
        .collect();
    let refs: Vec<&RgbImage> = frames.iter().collect();
    let grass = GrassModel::fit(&refs, &GrassParams::default()).expect("grass");
    let det = ClipDetector::new(grass, DetectParams::default());
    let img = read_frame(&seq.join("img1").join(&info.file_name)).expect("frame");
    let t = det.trace(&img, cam.as_ref(), 1.0);
    let mut o = img.clone();
    let (ww, _) = t.work_size;
    let s = t.work_scale as u32;
    for (i, v) in t.foreground.iter().enumerate() {
        if *v == 0 {
            continue;
        }
        let (x, y) = ((i % ww) as u32, (i / ww) as u32);
        for dy in 0..s {
            for dx in 0..s {
                let (u, w) = (x * s + dx, y * s + dy);
                if u < o.width() && w < o.height() {
                    let p = o.get_pixel_mut(u, w);
                    p.0 = [255, p.0[1] / 3, p.0[2] / 3];
                }
            }
        }
    }
    for (x, top) in t.field_top.iter().enumerate() {
        for dx in 0..s {
            let (u, w) = (x as u32 * s + dx, *top * s);
            if u < o.width() && w < o.height() {
                o.put_pixel(u, w, Rgb([255, 255, 0]));
            }
        }
    }
    for p in &labels.persons {
        if p.image_id == info.image_id && p.attributes.role != Role::Ball {
            if let Some(b) = &p.bbox_image {
                draw_box(&mut o, &b.to_box(), 1.0, Rgb([0, 255, 0]));
            }
        }
    }
    for (b, why) in &t.dropped {
        draw_box(&mut o, b, 1.0, Rgb([255, 0, 255]));
        println!("dropped {:?} {:?}", b, why);
    }
    for d in &t.detections {
        draw_box(&mut o, &d.image_box, 1.0, Rgb([0, 128, 255]));
    }
    let o = if a.len() >= 8 {
        let c: Vec<u32> = a[4..8].iter().map(|v| v.parse().expect("crop")).collect();
        let z: u32 = a.get(8).and_then(|v| v.parse().ok()).unwrap_or(1);
        let sub = image::imageops::crop_imm(&o, c[0], c[1], c[2] - c[0], c[3] - c[1]).to_image();
        image::imageops::resize(
            &sub,
            sub.width() * z,
            sub.height() * z,
            image::imageops::FilterType::Nearest,
        )
    } else {
        o
    };
    o.save(&a[3]).expect("write the image");
}
