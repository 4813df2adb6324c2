//! Measurement aid for the jersey reader: reads every ground-truth player box of synthetic
//! SoccerNet sequences, votes the reads per track id and prints tracklet and detection-weighted
//! precision / recall, per-read accuracy by expected digit height, and the mean time per read.
//!
//!     cargo run --release --example jersey_debug -- SEQ_DIR... [--dump DIR] [--step N]
//!
//! `--dump DIR` writes the misread boxes (x4, PNG) into DIR (created if missing).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use gsr::dataset::{read_frame, read_labels};
use gsr::geom::ImageBox;
use gsr::identify::jersey::{
    read_number_trace, torso_occluded, vote_number, DigitTemplates, JerseyParams, JerseyRead, Stage,
};
use gsr::state::{JerseyNumber, Role};
use rayon::prelude::*;

/// One read box: (track id, ground truth, expected digit height, read).
type BoxRead = (
    u64,
    Option<JerseyNumber>,
    f64,
    Option<JerseyRead>,
    Option<Stage>,
);

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut seqs = Vec::new();
    let mut dump: Option<PathBuf> = None;
    let mut step = 1usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--dump" => dump = it.next().map(PathBuf::from),
            "--step" => step = it.next().and_then(|s| s.parse().ok()).unwrap_or(1),
            _ => seqs.push(PathBuf::from(a)),
        }
    }
    if let Some(d) = &dump {
        std::fs::create_dir_all(d).expect("dump folder");
    }
    // JERSEY_DUMP_ALL: dump the unread boxes of every track (else one track in three).
    let dump_all = std::env::var("JERSEY_DUMP_ALL").is_ok();
    let mut params = JerseyParams::default();
    // Tuning overrides: JERSEY_SET="name=value,..." for a few scalar parameters.
    if let Ok(set) = std::env::var("JERSEY_SET") {
        for kv in set.split(',').filter(|s| !s.is_empty()) {
            let (k, v) = kv.split_once('=').expect("name=value");
            if k == "template_heights_px" {
                params.template_heights_px =
                    v.split('/').map(|x| x.parse().expect("number")).collect();
                continue;
            }
            if k == "fg_levels" {
                params.fg_levels = v.split('/').map(|x| x.parse().expect("number")).collect();
                continue;
            }
            let v: f64 = v.parse().expect("number");
            match k {
                "min_vote_reads" => params.min_vote_reads = v as usize,
                "min_vote_total" => params.min_vote_total = v,
                "vote_dominance" => params.vote_dominance = v,
                "min_ncc" => params.min_ncc = v,
                "min_margin" => params.min_margin = v,
                "max_crossing_mismatch" => params.max_crossing_mismatch = v as usize,
                "min_ring_shirt_share" => params.min_ring_shirt_share = v,
                "min_flank_shirt_share" => params.min_flank_shirt_share = v,
                "flank_width_ratio" => params.flank_width_ratio = v,
                "min_contrast_rgb" => params.min_contrast_rgb = v as f32,
                "perp_tolerance" => params.perp_tolerance = v as f32,
                "rival_ratio" => params.rival_ratio = v,
                "min_shirt_share" => params.min_shirt_share = v,
                "max_occluded_share" => params.max_occluded_share = v,
                "torso_side_margin_of_box" => params.torso_side_margin_of_box = v,
                "torso_top_of_box" => params.torso_top_of_box = v,
                "torso_bottom_of_box" => params.torso_bottom_of_box = v,
                "digit_height_of_box" => params.digit_height_of_box = v,
                "min_digit_height_px" => params.min_digit_height_px = v,
                "neighbour_gap_ratio" => params.neighbour_gap_ratio = v,
                "neighbour_height_ratio" => params.neighbour_height_ratio = v,
                "ring_width_ratio" => params.ring_width_ratio = v,
                "min_merged_aspect" => params.min_merged_aspect = v,
                "max_digit_aspect" => params.max_digit_aspect = v,
                "pair_gap_ratio" => params.pair_gap_ratio = v,
                "centre_lo" => params.centre_range_of_box.0 = v,
                "centre_hi" => params.centre_range_of_box.1 = v,
                "height_lo" => params.digit_height_range.0 = v,
                "height_hi" => params.digit_height_range.1 = v,
                _ => panic!("unknown parameter {k}"),
            }
        }
    }
    let t0 = Instant::now();
    let templates = DigitTemplates::new(&params);
    println!(
        "templates: {} in {:.1} ms",
        templates.len(),
        t0.elapsed().as_secs_f64() * 1e3
    );
    // Tracklet counters.
    let (mut tr_given, mut tr_right, mut tr_gt, mut tr_gt_right, mut tr_null_false) =
        (0, 0, 0, 0, 0);
    let (mut tr_wrong, mut tr_null) = (0, 0);
    // Detection-weighted counters.
    let (mut det_gt, mut det_right, mut det_wrong, mut det_null_missing) = (0usize, 0, 0, 0);
    // Per-read counters by expected digit height bucket: (boxes, reads, right).
    let mut by_h: BTreeMap<u32, (usize, usize, usize)> = BTreeMap::new();
    let (mut read_ns, mut reads_n) = (0u128, 0usize);
    // Unread boxes of numbered tracklets by the stage where the furthest hypothesis stopped.
    let mut stages: BTreeMap<String, usize> = BTreeMap::new();
    for seq in &seqs {
        let labels = read_labels(&seq.join("Labels-GameState.json")).expect("labels");
        let mut by_image: BTreeMap<&str, Vec<_>> = BTreeMap::new();
        for p in &labels.persons {
            let only = std::env::var("JERSEY_ONLY").ok();
            let keep = only
                .as_ref()
                .is_none_or(|o| *o == format!("{}:{}", p.image_id, p.track_id));
            if p.attributes.role == Role::Player && keep {
                if let Some(b) = &p.bbox_image {
                    by_image.entry(p.image_id.as_str()).or_default().push((
                        p.track_id,
                        p.attributes.jersey,
                        b.to_box(),
                    ));
                }
            }
        }
        // Every person box (players, goalkeepers, referees) can hide a player.
        let mut all_boxes: BTreeMap<&str, Vec<ImageBox>> = BTreeMap::new();
        for p in &labels.persons {
            if p.attributes.role != Role::Ball {
                if let Some(b) = &p.bbox_image {
                    all_boxes
                        .entry(p.image_id.as_str())
                        .or_default()
                        .push(b.to_box());
                }
            }
        }
        let name = seq.file_name().unwrap().to_string_lossy().to_string();
        let images: Vec<_> = labels.images.iter().step_by(step).collect();
        let per_frame: Vec<(Vec<BoxRead>, u128)> = images
            .par_iter()
            .map(|info| {
                let Some(boxes) = by_image.get(info.image_id.as_str()) else {
                    return (Vec::new(), 0);
                };
                let img = read_frame(&seq.join("img1").join(&info.file_name)).expect("frame");
                let mut ns = 0u128;
                let all: Vec<ImageBox> = all_boxes
                    .get(info.image_id.as_str())
                    .cloned()
                    .unwrap_or_default();
                let out = boxes
                    .iter()
                    .map(|(tid, gt, b)| {
                        let t = Instant::now();
                        let (r, stage) = if torso_occluded(b, &all, &params) {
                            (None, None)
                        } else {
                            match read_number_trace(&img, b, &templates, &params) {
                                Ok((r, inks)) => {
                                    if std::env::var_os("JERSEY_SHAPE").is_some() {
                                        let rh = inks
                                            .iter()
                                            .map(|d| d.inscribed_radius_px() / d.h_px as f64)
                                            .fold(0.0, f64::max);
                                        let xm = inks
                                            .iter()
                                            .map(|d| d.crossing_mismatch)
                                            .max()
                                            .unwrap_or(0);
                                        println!(
                                            "shape {} rh {rh:.3} h {} xm {xm} n {}",
                                            if Some(r.number) == *gt {
                                                "right"
                                            } else {
                                                "wrong"
                                            },
                                            inks[0].h_px,
                                            r.number
                                        );
                                    }
                                    (Some(r), None)
                                }
                                Err(s) => (None, Some(s)),
                            }
                        };
                        ns += t.elapsed().as_nanos();
                        if let (Some(d), None, Some(g)) = (&dump, r, gt) {
                            if b.h_px >= 60.0
                                && info.image_id.ends_with("0")
                                && (*tid % 3 == 0 || dump_all)
                            {
                                let file = d.join(format!(
                                    "{name}_{}_t{tid}_gt{g}_unread_{:?}.png",
                                    info.image_id, stage
                                ));
                                save_crop(&img, b, &file);
                            }
                        }
                        if let (Some(d), Some(r)) = (&dump, r) {
                            if Some(r.number) != *gt {
                                let gts = gt.map_or("null".to_string(), |g| g.to_string());
                                let file = d.join(format!(
                                    "{name}_{}_t{tid}_gt{gts}_read{}_c{:.2}.png",
                                    info.image_id, r.number, r.confidence
                                ));
                                save_crop(&img, b, &file);
                            }
                        }
                        (*tid, *gt, 0.16 * b.h_px, r, stage)
                    })
                    .collect();
                (out, ns)
            })
            .collect();
        let mut tracks: BTreeMap<u64, (Option<JerseyNumber>, Vec<JerseyRead>, usize)> =
            BTreeMap::new();
        let mut track_stages: BTreeMap<u64, BTreeMap<String, usize>> = BTreeMap::new();
        for (rows, ns) in &per_frame {
            read_ns += ns;
            for &(tid, gt, dh, r, stage) in rows {
                if gt.is_some() {
                    let key = stage.map_or("occluded-or-read".to_string(), |s| format!("{s:?}"));
                    *stages.entry(key.clone()).or_default() += 1;
                    *track_stages.entry(tid).or_default().entry(key).or_default() += 1;
                }
                reads_n += 1;
                let e = tracks.entry(tid).or_insert((gt, Vec::new(), 0));
                e.2 += 1;
                let bucket = by_h.entry(dh.floor().min(30.0) as u32).or_default();
                bucket.0 += 1;
                if let Some(r) = r {
                    e.1.push(r);
                    bucket.1 += 1;
                    if Some(r.number) == gt {
                        bucket.2 += 1;
                    }
                }
            }
        }
        let (mut s_given, mut s_right, mut s_gt, mut s_gt_right) = (0, 0, 0, 0);
        for (tid, (gt, reads, obs)) in &tracks {
            let v = vote_number(reads, *obs, &params);
            if gt.is_some() {
                tr_gt += 1;
                s_gt += 1;
                det_gt += obs;
            }
            match v {
                Some(n) => {
                    tr_given += 1;
                    s_given += 1;
                    if Some(n) == *gt {
                        tr_right += 1;
                        s_right += 1;
                        tr_gt_right += 1;
                        s_gt_right += 1;
                        det_right += obs;
                    } else {
                        tr_wrong += 1;
                        if gt.is_some() {
                            det_wrong += obs;
                        } else {
                            tr_null_false += 1;
                        }
                        println!(
                            "  {name} track {tid}: gt {:?} voted {n} from {} reads of {obs}: {}",
                            gt.map(|g| g.value()),
                            reads.len(),
                            summary(reads)
                        );
                    }
                }
                None => {
                    if gt.is_some() {
                        tr_null += 1;
                        det_null_missing += obs;
                        let st = track_stages.get(tid).map_or(String::new(), |m| {
                            m.iter()
                                .map(|(k, n)| format!("{k}:{n}"))
                                .collect::<Vec<_>>()
                                .join(" ")
                        });
                        println!(
                            "  {name} track {tid}: gt {:?} not voted, {} reads of {obs}: {} [{st}]",
                            gt.map(|g| g.value()),
                            reads.len(),
                            summary(reads)
                        );
                    }
                }
            }
        }
        println!(
            "{name}: tracklets {} with gt number {s_gt}, given {s_given}, right {s_right}, right of gt {s_gt_right}",
            tracks.len()
        );
    }
    let pct = |a: usize, b: usize| {
        if b == 0 {
            0.0
        } else {
            100.0 * a as f64 / b as f64
        }
    };
    println!("== tracklets");
    println!(
        "precision {:.1}% ({tr_right}/{tr_given}), recall {:.1}% ({tr_gt_right}/{tr_gt}), wrong {tr_wrong} (of which on null-gt tracklets {tr_null_false}), missed {tr_null}",
        pct(tr_right, tr_given),
        pct(tr_gt_right, tr_gt)
    );
    println!("== detections of tracklets with a gt number ({det_gt})");
    println!(
        "right {:.1}%, wrong {:.1}%, null {:.1}%",
        pct(det_right, det_gt),
        pct(det_wrong, det_gt),
        pct(det_null_missing, det_gt)
    );
    println!("== per read by expected digit height (0.16 x box height, px): boxes, read, right");
    for (h, (n, r, ok)) in &by_h {
        println!(
            "  {h:>2} px: {n:>6} boxes, read {:>5.1}%, right {:>5.1}% of reads",
            pct(*r, *n),
            pct(*ok, *r)
        );
    }
    println!("== boxes of numbered tracklets by stage of rejection");
    for (k, n) in &stages {
        println!("  {k:>18}: {n}");
    }
    println!(
        "mean time per read {:.4} ms over {reads_n} boxes",
        read_ns as f64 / reads_n.max(1) as f64 / 1e6
    );
}

fn summary(reads: &[JerseyRead]) -> String {
    let mut m: BTreeMap<u16, (usize, f64)> = BTreeMap::new();
    for r in reads {
        let e = m.entry(r.number.value()).or_default();
        e.0 += 1;
        e.1 += r.confidence;
    }
    m.iter()
        .map(|(n, (c, s))| format!("{n}x{c}({s:.1})"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn save_crop(img: &image::RgbImage, b: &gsr::geom::ImageBox, file: &std::path::Path) {
    let x0 = b.x_px.max(0.0) as u32;
    let y0 = b.y_px.max(0.0) as u32;
    let w = (b.w_px as u32).min(img.width().saturating_sub(x0)).max(1);
    let h = (b.h_px as u32).min(img.height().saturating_sub(y0)).max(1);
    let crop = image::imageops::crop_imm(img, x0, y0, w, h).to_image();
    let big = image::imageops::resize(&crop, w * 4, h * 4, image::imageops::FilterType::Nearest);
    let _ = big.save(file);
}
