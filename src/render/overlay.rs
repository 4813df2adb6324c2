//! Overlays: the pitch model projected with a camera and drawn over the frame, marking points,
//! a coloured frame border for the status, boxes with text labels (embedded DejaVu Sans Bold).

use image::{Rgb, RgbImage};

use crate::geom::Camera;
use crate::pitch::PitchClass;

/// Blends `c` into pixel (x, y) with weight `a` when inside the image.
fn blend(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>, a: f32) {
    if x < 0 || y < 0 || x >= img.width() as i64 || y >= img.height() as i64 {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    for k in 0..3 {
        p.0[k] = (p.0[k] as f32 * (1.0 - a) + c.0[k] as f32 * a).round() as u8;
    }
}

/// A line of `width_px` from a to b (square brush).
pub fn draw_line(img: &mut RgbImage, a: [f64; 2], b: [f64; 2], width_px: f64, c: Rgb<u8>) {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    if !len.is_finite() || len > 20_000.0 {
        return;
    }
    let steps = (len.ceil() as usize).max(1);
    let r = (width_px / 2.0).max(0.5);
    let ri = r.ceil() as i64;
    for s in 0..=steps {
        let t = s as f64 / steps as f64;
        let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r {
                    blend(img, x.round() as i64 + dx, y.round() as i64 + dy, c, 0.8);
                }
            }
        }
    }
}

/// A colour per class (line families in distinct hues).
pub fn class_colour(class: PitchClass) -> Rgb<u8> {
    use PitchClass::*;
    match class {
        SideLineTop | SideLineBottom | SideLineLeft | SideLineRight => Rgb([255, 40, 40]),
        MiddleLine | CircleCentral => Rgb([255, 220, 0]),
        BigRectLeftMain | BigRectLeftTop | BigRectLeftBottom | BigRectRightMain
        | BigRectRightTop | BigRectRightBottom => Rgb([0, 200, 255]),
        SmallRectLeftMain | SmallRectLeftTop | SmallRectLeftBottom | SmallRectRightMain
        | SmallRectRightTop | SmallRectRightBottom => Rgb([255, 0, 255]),
        CircleLeft | CircleRight => Rgb([255, 140, 0]),
        _ => Rgb([120, 255, 120]),
    }
}

/// Draws every pitch class projected with `cam` (lens distortion included).
pub fn draw_pitch_model(img: &mut RgbImage, cam: &Camera) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let width_px = (w / 640.0).clamp(1.0, 3.0);
    let margin = 0.5 * w.max(h);
    for class in PitchClass::ALL {
        let pts: Vec<Option<[f64; 2]>> = class
            .sample(0.5)
            .into_iter()
            .map(|p| {
                cam.project(p).map(|q| [q.x_px, q.y_px]).filter(|q| {
                    q[0] > -margin && q[1] > -margin && q[0] < w + margin && q[1] < h + margin
                })
            })
            .collect();
        for s in pts.windows(2) {
            if let (Some(a), Some(b)) = (s[0], s[1]) {
                draw_line(img, a, b, width_px, class_colour(class));
            }
        }
    }
}

/// Small dots at the given pixels.
pub fn draw_points(img: &mut RgbImage, pts: &[[f64; 2]], c: Rgb<u8>) {
    for p in pts {
        for dy in -1..=1 {
            for dx in -1..=1 {
                blend(
                    img,
                    p[0].round() as i64 + dx,
                    p[1].round() as i64 + dy,
                    c,
                    0.9,
                );
            }
        }
    }
}

/// A border in `c` (green for calibrated, red for rejected).
pub fn draw_border(img: &mut RgbImage, c: Rgb<u8>) {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let t = (w / 200).max(3);
    for y in 0..h {
        for x in 0..w {
            if x < t || y < t || x >= w - t || y >= h - t {
                blend(img, x, y, c, 1.0);
            }
        }
    }
}

/// The outline of a box, `width_px` thick.
pub fn draw_box(img: &mut RgbImage, b: &crate::geom::ImageBox, width_px: f64, c: Rgb<u8>) {
    let (x0, y0) = (b.x_px, b.y_px);
    let (x1, y1) = (b.x_px + b.w_px, b.y_px + b.h_px);
    for (a, e) in [
        ([x0, y0], [x1, y0]),
        ([x1, y0], [x1, y1]),
        ([x1, y1], [x0, y1]),
        ([x0, y1], [x0, y0]),
    ] {
        draw_line(img, a, e, width_px, c);
    }
}

/// `text` with its top-left corner at (x, y), `height_px` tall, in `c` on a dark plate.
pub fn draw_label(img: &mut RgbImage, text: &str, x: f64, y: f64, height_px: f64, c: Rgb<u8>) {
    use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
    let Ok(font) = FontRef::try_from_slice(dejavu::sans::bold()) else {
        return;
    };
    let scale = PxScale::from(height_px.max(4.0) as f32);
    let scaled = font.as_scaled(scale);
    let width: f32 = text
        .chars()
        .map(|ch| scaled.h_advance(font.glyph_id(ch)))
        .sum();
    let pad = (0.15 * height_px).ceil() as i64;
    for py in (y as i64 - pad)..(y as i64 + height_px.ceil() as i64 + pad) {
        for px in (x as i64 - pad)..(x as i64 + width.ceil() as i64 + pad) {
            blend(img, px, py, Rgb([15, 15, 15]), 0.6);
        }
    }
    let mut pen = x as f32;
    let baseline = y as f32 + scaled.ascent();
    for ch in text.chars() {
        let id = font.glyph_id(ch);
        let glyph = id.with_scale_and_position(scale, point(pen, baseline));
        pen += scaled.h_advance(id);
        if let Some(outlined) = font.outline_glyph(glyph) {
            let bb = outlined.px_bounds();
            outlined.draw(|gx, gy, cov| {
                blend(
                    img,
                    bb.min.x as i64 + gx as i64,
                    bb.min.y as i64 + gy as i64,
                    c,
                    cov.min(1.0),
                );
            });
        }
    }
}

/// A box with `text` above it, both sized for the image (lines 1-3 px, text 9-24 px).
pub fn draw_labelled_box(img: &mut RgbImage, b: &crate::geom::ImageBox, text: &str, c: Rgb<u8>) {
    let line = (img.width() as f64 / 960.0).clamp(1.0, 3.0);
    let size = (img.height() as f64 / 60.0).clamp(9.0, 24.0);
    draw_box(img, b, line, c);
    draw_label(img, text, b.x_px, b.y_px - size - 2.0, size, c);
}

/// A distinct colour for an id (golden-ratio hue steps).
pub fn id_colour(id: u64) -> Rgb<u8> {
    let h = (id as f64 * 0.618_033_988_749_895).fract() * 6.0;
    let x = 1.0 - (h % 2.0 - 1.0).abs();
    let (r, g, b) = match h as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    let v = |c: f64| (60.0 + 195.0 * c) as u8;
    Rgb([v(r), v(g), v(b)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_and_labels_paint_where_asked() {
        let mut img = RgbImage::new(100, 60);
        draw_box(
            &mut img,
            &crate::geom::ImageBox::new(10.0, 10.0, 30.0, 20.0),
            1.0,
            Rgb([255, 0, 0]),
        );
        assert_eq!(img.get_pixel(25, 10).0[0], 204);
        assert_eq!(img.get_pixel(25, 20).0, [0, 0, 0], "inside stays");
        draw_label(&mut img, "17", 50.0, 30.0, 14.0, Rgb([255, 255, 255]));
        let lit = (50..80)
            .flat_map(|x| (30..44).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0[0] > 128)
            .count();
        assert!(lit > 10, "{lit}");
        assert_ne!(id_colour(1), id_colour(2));
    }

    #[test]
    fn the_model_is_drawn_where_the_camera_projects_it() {
        let cam = Camera::with_angles(0.0, 75.0, 0.0, 600.0, [320.0, 180.0], [0.0, 57.0, -17.0]);
        let mut img = RgbImage::new(640, 360);
        draw_pitch_model(&mut img, &cam);
        // The middle line's projection at the image centre column is painted.
        let spot = cam
            .project(crate::geom::WorldPoint::new(0.0, 0.0, 0.0))
            .unwrap();
        let p = img.get_pixel(spot.x_px.round() as u32, spot.y_px.round() as u32);
        assert!(p.0.iter().any(|v| *v > 100), "{p:?}");
        // Far from every line, nothing is painted.
        assert_eq!(img.get_pixel(5, 5).0, [0, 0, 0]);
    }
}
