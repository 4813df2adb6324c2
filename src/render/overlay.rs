//! Overlays: the pitch model projected with a camera and drawn over the frame, marking points,
//! and a coloured frame border for the status.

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

#[cfg(test)]
mod tests {
    use super::*;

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
