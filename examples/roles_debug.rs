//! Per-box dump of the still identification on YOLO-labelled frames (a measurement aid for the
//! role rules): `cargo run --release --example roles_debug -- IMAGES_DIR LABELS_DIR
//! [--display-aspect 1.7778] [--all]`. Prints one tab-separated row per matched box (with
//! --all, per detected box; unmatched ones have true role "-"): image, true role (YOLO 1
//! goalkeeper, 2 player, 3 referee), predicted role, team, shirt and shorts CIELAB, distances
//! to the two team centres of the frame's kits, pitch x and y, box height. The people beyond
//! the lines are left out first, as `identify_frame` and `gsr real-report` leave them out.

use std::path::PathBuf;

use gsr::calib::CalibParams;
use gsr::dataset::{list_frames, read_yolo_labels};
use gsr::detect::DetectParams;
use gsr::eval::detection::{match_image, DetectionBox};
use gsr::identify::team::{cluster_teams, TeamParams};
use gsr::identify::{kit_descriptor, reference_grass_luminance, IdentifyParams, TrackletEvidence};
use gsr::pipeline::calibration::{calibrate_clip_files, FrameOptions};
use gsr::pipeline::detection::detect_and_observe_files;
use gsr::pipeline::identification::identify_frame;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let images = PathBuf::from(&args[0]);
    let labels = PathBuf::from(&args[1]);
    let aspect = args
        .iter()
        .position(|a| a == "--display-aspect")
        .map(|i| args[i + 1].parse::<f64>().expect("aspect"));
    let files = list_frames(&images).expect("frames");
    let options = FrameOptions {
        display_aspect: aspect,
        independent: true,
    };
    let clip = calibrate_clip_files(&files, &CalibParams::default(), options, &|_| {})
        .expect("calibration");
    let all = args.iter().any(|a| a == "--all");
    let idp = IdentifyParams::default();
    let dp = DetectParams::default();
    let detected = detect_and_observe_files(&files, &clip, &dp, &idp, &|_| {}).expect("detection");
    println!("image\ttrue\tpred\tteam\tL\ta\tb\tsL\tsa\tsb\td0\td1\tx\ty\th\tpix\tgrass\tw");
    for (f, d) in files.iter().zip(&detected) {
        let stem = f.file_stem().unwrap().to_string_lossy().to_string();
        let gt = read_yolo_labels(&labels.join(format!("{stem}.txt")), d.width, d.height)
            .expect("labels");
        let gt: Vec<_> = gt.into_iter().filter(|b| b.class != 0).collect();
        let gt_boxes: Vec<DetectionBox> = gt
            .iter()
            .map(|b| DetectionBox::new(b.image_box, None))
            .collect();
        // As identify_frame and the report: the people beyond the lines left out first.
        let kept: Vec<usize> = (0..d.detections.len())
            .filter(|&i| !d.detections[i].is_beyond_lines(&dp))
            .collect();
        let pred: Vec<DetectionBox> = kept
            .iter()
            .map(|&i| DetectionBox::new(d.detections[i].image_box, None))
            .collect();
        let attrs = identify_frame(&d.detections, &d.evidence, &dp, &idp);
        let ev: Vec<TrackletEvidence> = kept
            .iter()
            .map(|&i| TrackletEvidence {
                kits: d.evidence.get(i).and_then(|e| e.kit).into_iter().collect(),
                observations: 1,
                ..Default::default()
            })
            .collect();
        let reference = reference_grass_luminance(&ev);
        let kits: Vec<_> = ev
            .iter()
            .map(|t| kit_descriptor(&t.kits, reference))
            .collect();
        let still_team = TeamParams {
            min_start_separation_delta_e: idp.role.still.team_start_separation_delta_e,
            ..idp.team.clone()
        };
        let clusters = cluster_teams(&kits, &vec![1.0; kits.len()], &still_team);
        let matches = match_image(&gt_boxes, &pred, 0.5);
        for pred_index in 0..pred.len() {
            let truth = match matches.iter().find(|m| m.pred_index == pred_index) {
                Some(m) => match gt[m.gt_index].class {
                    1 => "goalkeeper",
                    2 => "player",
                    3 => "referee",
                    _ => "?",
                },
                None if all => "-",
                None => continue,
            };
            let a = attrs[kept[pred_index]];
            let k = kits[pred_index];
            let (s, sh) = match k {
                Some(k) => (k.shirt_lab, k.shorts_lab.unwrap_or([f32::NAN; 3])),
                None => ([f32::NAN; 3], [f32::NAN; 3]),
            };
            let dd = clusters
                .as_ref()
                .map(|c| c.distances[pred_index])
                .unwrap_or([f32::NAN; 2]);
            let det = &d.detections[kept[pred_index]];
            let (x, y) = det.pitch.map_or((f64::NAN, f64::NAN), |p| (p.x_m, p.y_m));
            let sample = d.evidence.get(kept[pred_index]).and_then(|e| e.kit);
            let pix = sample.map_or(0, |s| s.shirt_pixels);
            let grass = sample.and_then(|s| s.grass_luminance).unwrap_or(f32::NAN)
                / reference.unwrap_or(f32::NAN);
            println!(
                "{stem}\t{truth}\t{}\t{}\t{:.1}\t{:.1}\t{:.1}\t{:.1}\t{:.1}\t{:.1}\t{:.1}\t{:.1}\t{x:.1}\t{y:.1}\t{:.0}\t{pix}\t{grass:.2}\t{:.0}",
                a.role.as_str(),
                a.team.map_or("-", |t| t.as_str()),
                s[0], s[1], s[2], sh[0], sh[1], sh[2], dd[0], dd[1],
                det.image_box.h_px,
                det.image_box.w_px
            );
        }
    }
}
