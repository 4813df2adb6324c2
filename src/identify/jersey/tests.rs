//! Reader and vote tests on shirt patches drawn here with ab_glyph (not the synth renderer).

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use image::{Rgb, RgbImage};

use super::*;

const GRASS: [u8; 3] = [62, 128, 55];

/// Deterministic noise in [-amp, amp].
fn noise(i: u32, amp: f32) -> f32 {
    let mut x = i.wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    x ^= x >> 15;
    x = x.wrapping_mul(0x2C1B_3C6D);
    x ^= x >> 12;
    (x % 1000) as f32 / 999.0 * 2.0 * amp - amp
}

/// A grass image with one athlete-like figure whose box is returned: head, a shirt torso
/// carrying `text` with digits `digit_px` tall (squeezed by `squeeze`), shorts, legs.
fn athlete(
    text: &str,
    digit_px: f64,
    squeeze: f64,
    shirt: [u8; 3],
    ink: [u8; 3],
) -> (RgbImage, ImageBox) {
    let h = (digit_px / 0.16).round();
    let w = (0.36 * h).round();
    let (bx, by) = (20.0, 10.0);
    let (iw, ih) = ((bx + w + 20.0) as u32, (by + h + 10.0) as u32);
    let mut img = RgbImage::from_pixel(iw, ih, Rgb(GRASS));
    let mut fill = |x0: f64, y0: f64, x1: f64, y1: f64, c: [u8; 3]| {
        for y in y0.round() as u32..y1.round() as u32 {
            for x in x0.round() as u32..x1.round() as u32 {
                img.put_pixel(x, y, Rgb(c));
            }
        }
    };
    fill(
        bx + 0.3 * w,
        by,
        bx + 0.7 * w,
        by + 0.13 * h,
        [225, 180, 150],
    );
    fill(bx, by + 0.13 * h, bx + w, by + 0.55 * h, shirt);
    fill(
        bx + 0.1 * w,
        by + 0.55 * h,
        bx + 0.9 * w,
        by + 0.72 * h,
        [30, 30, 35],
    );
    fill(
        bx + 0.15 * w,
        by + 0.72 * h,
        bx + 0.4 * w,
        by + h,
        [225, 180, 150],
    );
    fill(
        bx + 0.6 * w,
        by + 0.72 * h,
        bx + 0.85 * w,
        by + h,
        [225, 180, 150],
    );
    let font = FontRef::try_from_slice(dejavu::sans::bold()).unwrap();
    let sy = (digit_px / 0.626) as f32;
    let scale = PxScale {
        x: sy * squeeze as f32,
        y: sy,
    };
    let scaled = font.as_scaled(scale);
    let width: f32 = text
        .chars()
        .map(|c| scaled.h_advance(font.glyph_id(c)))
        .sum();
    let (cx, cy) = (bx + 0.5 * w, by + 0.34 * h);
    let mut x = cx as f32 - width / 2.0;
    let baseline = (cy + digit_px / 2.0) as f32;
    for ch in text.chars() {
        let id = font.glyph_id(ch);
        let g = id.with_scale_and_position(scale, point(x, baseline));
        x += scaled.h_advance(id);
        if let Some(o) = font.outline_glyph(g) {
            let bnd = o.px_bounds();
            o.draw(|gx, gy, c| {
                let (px, py) = (bnd.min.x as i64 + gx as i64, bnd.min.y as i64 + gy as i64);
                if px >= 0 && py >= 0 && (px as u32) < iw && (py as u32) < ih {
                    let p = img.get_pixel_mut(px as u32, py as u32);
                    for (d, &i) in p.0.iter_mut().zip(ink.iter()) {
                        *d = (i as f32 * c + *d as f32 * (1.0 - c)).round() as u8;
                    }
                }
            });
        }
    }
    add_noise(&mut img, 6.0);
    (img, ImageBox::new(bx, by, w, h))
}

fn add_noise(img: &mut RgbImage, amp: f32) {
    let w = img.width();
    for (x, y, p) in img.enumerate_pixels_mut() {
        for k in 0..3 {
            let n = noise((y * w + x) * 3 + k as u32, amp);
            p.0[k] = (p.0[k] as f32 + n).clamp(0.0, 255.0) as u8;
        }
    }
}

fn setup() -> (JerseyParams, DigitTemplates) {
    let p = JerseyParams::default();
    let t = DigitTemplates::new(&p);
    (p, t)
}

#[test]
fn numbers_on_shirts_are_read_at_several_sizes_squeezes_and_colours() {
    let (p, t) = setup();
    let kits: [([u8; 3], [u8; 3]); 4] = [
        ([200, 30, 40], [245, 245, 245]),
        ([240, 240, 240], [25, 25, 30]),
        ([30, 40, 120], [245, 245, 245]),
        ([240, 210, 40], [25, 25, 30]),
    ];
    let cases = [
        ("7", 14.0, 1.0),
        ("23", 12.0, 0.9),
        ("18", 16.0, 0.7),
        ("35", 20.0, 0.6),
        ("4", 24.0, 0.8),
        ("10", 30.0, 1.0),
        ("29", 18.0, 0.75),
    ];
    let mut failures = Vec::new();
    for (k, (shirt, ink)) in kits.iter().enumerate() {
        for (text, dh, sq) in cases {
            let (img, b) = athlete(text, dh, sq, *shirt, *ink);
            let r = read_number(&img, &b, &t, &p);
            if r.map(|r| r.number.to_string()) != Some(text.to_string()) {
                failures.push(format!("kit {k} {text} {dh}px x{sq}: {r:?}"));
            }
        }
    }
    // A reader that never answers, or answers wrongly, fails; allow one miss in 28.
    assert!(failures.len() <= 1, "{failures:#?}");
}

#[test]
fn reads_are_deterministic_and_confident() {
    let (p, t) = setup();
    let (img, b) = athlete("26", 16.0, 0.9, [30, 40, 120], [245, 245, 245]);
    let a = read_number(&img, &b, &t, &p).expect("read");
    assert_eq!(a, read_number(&img, &b, &t, &p).unwrap());
    assert!(a.confidence > 0.3 && a.confidence <= 1.0, "{a:?}");
}

#[test]
fn blank_shirt_grass_and_tiny_boxes_give_none() {
    let (p, t) = setup();
    // Blank shirt: the figure without a number.
    let (img, b) = athlete("", 16.0, 1.0, [200, 30, 40], [245, 245, 245]);
    assert_eq!(read_number(&img, &b, &t, &p), None);
    // Grass only.
    let mut grass = RgbImage::from_pixel(80, 140, Rgb(GRASS));
    add_noise(&mut grass, 12.0);
    assert_eq!(
        read_number(&grass, &ImageBox::new(10.0, 10.0, 40.0, 110.0), &t, &p),
        None
    );
    // A number too small to be legible (expected digit height under 9 px).
    let (img, b) = athlete("23", 7.0, 1.0, [200, 30, 40], [245, 245, 245]);
    assert_eq!(read_number(&img, &b, &t, &p), None);
    // Degenerate and off-image boxes.
    assert_eq!(
        read_number(&img, &ImageBox::new(0.0, 0.0, f64::NAN, 80.0), &t, &p),
        None
    );
    assert_eq!(
        read_number(&img, &ImageBox::new(5000.0, 5000.0, 30.0, 90.0), &t, &p),
        None
    );
}

#[test]
fn a_box_behind_another_is_occluded_and_the_front_one_is_not() {
    let p = JerseyParams::default();
    let back = ImageBox::new(100.0, 100.0, 30.0, 90.0);
    let front = ImageBox::new(110.0, 110.0, 30.0, 90.0);
    assert!(torso_occluded(&back, &[back, front], &p));
    assert!(!torso_occluded(&front, &[back, front], &p));
    assert!(!torso_occluded(&back, &[back], &p));
}

fn read(n: u16, c: f64) -> JerseyRead {
    JerseyRead {
        number: JerseyNumber::new(n).unwrap(),
        confidence: c,
    }
}

#[test]
fn vote_needs_enough_consistent_reads() {
    let p = JerseyParams::default();
    assert_eq!(vote_number(&[], 100, &p), None);
    // One clear read is as good as a still's (still_min_confidence); a weak one is not.
    assert_eq!(
        vote_number(&[read(7, 0.9)], 100, &p),
        Some(JerseyNumber::new(7).unwrap())
    );
    assert_eq!(vote_number(&[read(7, 0.7)], 100, &p), None);
    // Exactly a still's confidence is enough, as for a still; the two defaults are one rule.
    assert_eq!(
        vote_number(&[read(7, 0.8)], 100, &p),
        Some(JerseyNumber::new(7).unwrap())
    );
    assert_eq!(p.min_vote_total, p.still_min_confidence);
    // Two weak reads that add up to a clear one.
    assert_eq!(
        vote_number(&[read(7, 0.45), read(7, 0.4)], 100, &p),
        Some(JerseyNumber::new(7).unwrap())
    );
    // A clear read against a rival is not enough.
    assert_eq!(vote_number(&[read(7, 0.9), read(1, 0.4)], 100, &p), None);
    let agree = [read(23, 0.8), read(23, 0.7), read(23, 0.9)];
    assert_eq!(
        vote_number(&agree, 100, &p),
        Some(JerseyNumber::new(23).unwrap())
    );
    // Conflicting reads: no clear winner.
    let conflict = [read(23, 0.8), read(3, 0.8), read(23, 0.7), read(3, 0.7)];
    assert_eq!(vote_number(&conflict, 100, &p), None);
    // A clear majority wins over a stray read.
    let mostly = [
        read(14, 0.9),
        read(14, 0.8),
        read(14, 0.9),
        read(14, 0.8),
        read(4, 0.3),
    ];
    assert_eq!(
        vote_number(&mostly, 100, &p),
        Some(JerseyNumber::new(14).unwrap())
    );
    // Too little confidence in total.
    assert_eq!(vote_number(&[read(9, 0.3), read(9, 0.3)], 100, &p), None);
}

/// A 3x3 box blur of `img`, `times` times (motion blur and JPEG soften digit edges).
fn blur(img: &RgbImage, times: usize) -> RgbImage {
    let mut cur = img.clone();
    for _ in 0..times {
        let mut next = cur.clone();
        let (w, h) = (cur.width() as i64, cur.height() as i64);
        for y in 0..h {
            for x in 0..w {
                let mut s = [0u32; 3];
                let mut n = 0;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (xx, yy) = (x + dx, y + dy);
                        if xx >= 0 && yy >= 0 && xx < w && yy < h {
                            let q = cur.get_pixel(xx as u32, yy as u32).0;
                            (0..3).for_each(|k| s[k] += q[k] as u32);
                            n += 1;
                        }
                    }
                }
                next.put_pixel(x as u32, y as u32, Rgb(s.map(|v| (v / n) as u8)));
            }
        }
        cur = next;
    }
    cur
}

#[test]
fn blurred_numbers_are_read_at_small_sizes() {
    let (p, t) = setup();
    let kits: [([u8; 3], [u8; 3]); 4] = [
        ([200, 30, 40], [245, 245, 245]),
        ([240, 240, 240], [25, 25, 30]),
        ([30, 40, 120], [245, 245, 245]),
        ([240, 210, 40], [25, 25, 30]),
    ];
    // One blur pass: a dark number's light shirt gets a blurred outline that encloses the
    // number. Two passes: the strokes of "35" and "66" run into each other at the middle
    // level of the shirt-number axis and part only at the higher one.
    let cases = [
        ("35", 11.0, 0.8, 1),
        ("12", 12.0, 0.7, 1),
        ("27", 10.0, 0.8, 1),
        ("35", 11.0, 0.8, 2),
        ("66", 12.0, 0.6, 2),
    ];
    let mut single = p.clone();
    single.fg_levels = vec![0.5];
    let (mut failures, mut single_right) = (Vec::new(), 0);
    for (k, (shirt, ink)) in kits.iter().enumerate() {
        for (text, dh, sq, times) in cases {
            let (img, b) = athlete(text, dh, sq, *shirt, *ink);
            let img = blur(&img, times);
            let r = read_number(&img, &b, &t, &p).map(|r| r.number.to_string());
            if r.as_deref() != Some(text) {
                failures.push(format!("kit {k} {text} {dh}px x{sq} blur {times}: {r:?}"));
            }
            let s = read_number(&img, &b, &t, &single).map(|r| r.number.to_string());
            single_right += usize::from(s.as_deref() == Some(text));
        }
    }
    assert!(failures.len() <= 1, "{failures:#?}");
    // The middle level alone reads far fewer of them.
    assert!(single_right <= 12, "{single_right}");
}

/// Paints the solid silhouette of a 4 `h_px` tall centred at (`cx`, `cy`): its triangle filled
/// and a thick stem, ink everywhere a 4 would enclose.
fn solid_four(img: &mut RgbImage, cx: f64, cy: f64, h_px: f64, colour: [u8; 3]) {
    let w = 0.7 * h_px;
    let (x0, y0) = (cx - w / 2.0, cy - h_px / 2.0);
    for y in 0..img.height() {
        for x in 0..img.width() {
            let (u, v) = ((x as f64 + 0.5 - x0) / w, (y as f64 + 0.5 - y0) / h_px);
            let triangle = (0.0..=0.75).contains(&v) && u <= 1.0 && u >= 0.75 * (1.0 - v / 0.75);
            let stem = (0.45..=0.95).contains(&u) && (0.0..=1.0).contains(&v);
            if triangle || stem {
                img.put_pixel(x, y, Rgb(colour));
            }
        }
    }
}

#[test]
fn a_blob_on_the_back_is_not_read_as_a_lone_digit() {
    // A white patch of digit height on a plain shirt, shaped like a 4 with no counter (a
    // shoulder panel or a sleeve of a side view, as on real kits): the templates match it, but
    // it is no drawing of strokes.
    let (p, t) = setup();
    let (mut img, b) = athlete("", 18.0, 1.0, [40, 120, 60], [245, 245, 245]);
    let (cx, cy) = (b.x_px + 0.5 * b.w_px, b.y_px + 0.34 * b.h_px);
    solid_four(&mut img, cx, cy, 18.0, [245, 245, 245]);
    assert_eq!(read_number(&img, &b, &t, &p), None);
    // Each structural check alone refuses it, and without both it is read as a 4.
    let lax = JerseyParams {
        max_stroke_radius_of_height: 1.0,
        max_crossing_mismatch: 24,
        ..p.clone()
    };
    let loose = read_number(&img, &b, &t, &lax).map(|r| r.number.value());
    assert_eq!(loose, Some(4));
    let strokes_only = JerseyParams {
        max_crossing_mismatch: 24,
        ..p.clone()
    };
    assert_eq!(
        read_number_diag(&img, &b, &t, &strokes_only),
        Err(Stage::Stroke)
    );
    let crossings_only = JerseyParams {
        max_stroke_radius_of_height: 1.0,
        ..p.clone()
    };
    assert_eq!(
        read_number_diag(&img, &b, &t, &crossings_only),
        Err(Stage::Crossings)
    );
}
