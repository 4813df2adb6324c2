//! The minimap: a top view of the pitch with every athlete, and side-by-side animation frames
//! (the broadcast frame with boxes next to the minimap) written as an animated GIF.

use std::path::Path;

use image::{Rgb, RgbImage};

use super::overlay::{draw_label, draw_labelled_box, draw_line};
use crate::geom::ImageBox;
use crate::pitch::{PitchClass, HALF_LENGTH_M, HALF_WIDTH_M};
use crate::state::{Attributes, Role, Team};

/// Colour and label of an athlete in overlays and on the minimap: left team blue, right team
/// red (goalkeepers lighter), referees yellow, other grey, players and goalkeepers without a
/// team white / light grey; the
/// label is the track id, role/side and jersey number.
pub fn athlete_style(track_id: u64, a: &Attributes) -> (Rgb<u8>, String) {
    let side = match a.team {
        Some(Team::Left) => "L",
        Some(Team::Right) => "R",
        None => "",
    };
    let (colour, role) = match (a.role, a.team) {
        (Role::Player, Some(Team::Left)) => (Rgb([40, 120, 255]), ""),
        (Role::Player, Some(Team::Right)) => (Rgb([255, 50, 50]), ""),
        (Role::Player, None) => (Rgb([255, 255, 255]), ""),
        (Role::Goalkeeper, Some(Team::Left)) => (Rgb([140, 220, 255]), "GK"),
        (Role::Goalkeeper, Some(Team::Right)) => (Rgb([255, 160, 200]), "GK"),
        (Role::Goalkeeper, None) => (Rgb([220, 220, 220]), "GK"),
        (Role::Referee, _) => (Rgb([255, 230, 0]), "REF"),
        _ => (Rgb([150, 150, 150]), "OTH"),
    };
    let number = a
        .jersey
        .map(|j| format!(" #{}", j.value()))
        .unwrap_or_default();
    (colour, format!("{track_id} {role}{side}{number}"))
}

/// Size of the minimap.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimapParams {
    /// Image height in pixels (the width follows the pitch's aspect); default 360.
    pub height_px: u32,
    /// Grass shown around the pitch, metres; default 4.
    pub margin_m: f64,
}

impl Default for MinimapParams {
    fn default() -> Self {
        MinimapParams {
            height_px: 360,
            margin_m: 4.0,
        }
    }
}

/// One athlete on the minimap.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimapDot {
    pub x_m: f64,
    pub y_m: f64,
    pub colour: Rgb<u8>,
    /// Drawn beside the dot (jersey number), if any.
    pub label: Option<String>,
    /// Ground truth: a small faint ring instead of a filled dot.
    pub faint: bool,
}

/// Pixels per metre and the image size of a minimap.
fn scale(p: &MinimapParams) -> (f64, u32, u32) {
    let h_m = 2.0 * (HALF_WIDTH_M + p.margin_m);
    let w_m = 2.0 * (HALF_LENGTH_M + p.margin_m);
    let k = p.height_px.max(40) as f64 / h_m;
    (k, (w_m * k).round() as u32, p.height_px.max(40))
}

/// Pitch metres to minimap pixels.
pub fn to_minimap(x_m: f64, y_m: f64, p: &MinimapParams) -> [f64; 2] {
    let (k, _, _) = scale(p);
    [
        (x_m + HALF_LENGTH_M + p.margin_m) * k,
        (y_m + HALF_WIDTH_M + p.margin_m) * k,
    ]
}

fn disc(img: &mut RgbImage, c: [f64; 2], r: f64, colour: Rgb<u8>, ring: bool) {
    let (w, h) = (img.width() as i64, img.height() as i64);
    for y in (c[1] - r - 1.0).floor() as i64..=(c[1] + r + 1.0).ceil() as i64 {
        for x in (c[0] - r - 1.0).floor() as i64..=(c[0] + r + 1.0).ceil() as i64 {
            if x < 0 || y < 0 || x >= w || y >= h {
                continue;
            }
            let d = ((x as f64 + 0.5 - c[0]).powi(2) + (y as f64 + 0.5 - c[1]).powi(2)).sqrt();
            let cov = if ring {
                (1.0 - ((d - r).abs() - 0.6).max(0.0)).clamp(0.0, 1.0) * 0.7
            } else {
                (r + 0.5 - d).clamp(0.0, 1.0)
            };
            if cov > 0.0 {
                let px = img.get_pixel_mut(x as u32, y as u32);
                for k in 0..3 {
                    px.0[k] = (px.0[k] as f64 * (1.0 - cov) + colour.0[k] as f64 * cov) as u8;
                }
            }
        }
    }
}

/// The empty pitch: grass, the ground markings, the goals.
pub fn pitch_image(p: &MinimapParams) -> RgbImage {
    let (k, w, h) = scale(p);
    let mut img = RgbImage::from_pixel(w, h, Rgb([40, 110, 50]));
    // Mowing stripes, 5.25 m wide, for orientation.
    for x in 0..w {
        let x_m = x as f64 / k - p.margin_m - HALF_LENGTH_M;
        if (((x_m + HALF_LENGTH_M) / 5.25).floor() as i64) % 2 == 0 {
            for y in 0..h {
                img.put_pixel(x, y, Rgb([46, 122, 56]));
            }
        }
    }
    let line = (k * 0.25).clamp(1.0, 2.5);
    let white = Rgb([235, 235, 235]);
    for class in PitchClass::ALL {
        if class.is_goal() {
            continue;
        }
        let pts: Vec<[f64; 2]> = class
            .sample(0.5)
            .into_iter()
            .map(|q| to_minimap(q.x_m, q.y_m, p))
            .collect();
        let closed = class == PitchClass::CircleCentral;
        for s in pts.windows(2) {
            draw_line(&mut img, s[0], s[1], line, white);
        }
        if closed {
            if let (Some(a), Some(b)) = (pts.last(), pts.first()) {
                draw_line(&mut img, *a, *b, line, white);
            }
        }
    }
    // Goals: 7.32 m mouths drawn as short bars behind the goal lines.
    for side in [-1.0, 1.0] {
        let x = side * (HALF_LENGTH_M + 1.0);
        let a = to_minimap(x, -3.66, p);
        let b = to_minimap(x, 3.66, p);
        draw_line(&mut img, a, b, (k * 1.2).max(2.0), Rgb([250, 250, 250]));
    }
    img
}

/// The minimap with its dots (faint ones first, so predictions stay on top).
pub fn draw_minimap(dots: &[MinimapDot], p: &MinimapParams) -> RgbImage {
    let mut img = pitch_image(p);
    let (k, _, _) = scale(p);
    let r = (k * 0.7).clamp(2.0, 6.0);
    for faint in [true, false] {
        for d in dots.iter().filter(|d| d.faint == faint) {
            if !(d.x_m.is_finite() && d.y_m.is_finite()) {
                continue;
            }
            let c = to_minimap(d.x_m, d.y_m, p);
            if faint {
                disc(&mut img, c, r + 1.0, d.colour, true);
            } else {
                disc(&mut img, c, r + 1.0, Rgb([10, 10, 10]), false);
                disc(&mut img, c, r, d.colour, false);
                if let Some(l) = &d.label {
                    draw_label(
                        &mut img,
                        l,
                        c[0] + r + 1.0,
                        c[1] - r - 2.0,
                        (2.2 * r).max(9.0),
                        d.colour,
                    );
                }
            }
        }
    }
    img
}

/// One boxed athlete on a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameBox {
    pub image_box: ImageBox,
    pub colour: Rgb<u8>,
    pub label: String,
}

/// The frame (with its boxes, scaled to `height_px`) and the minimap side by side.
pub fn side_by_side(frame: &RgbImage, boxes: &[FrameBox], map: &RgbImage) -> RgbImage {
    let h = map.height();
    let s = h as f64 / frame.height().max(1) as f64;
    let fw = ((frame.width() as f64 * s).round() as u32).max(1);
    let mut small = image::imageops::resize(frame, fw, h, image::imageops::FilterType::Triangle);
    for b in boxes {
        let ib = ImageBox::new(
            b.image_box.x_px * s,
            b.image_box.y_px * s,
            b.image_box.w_px * s,
            b.image_box.h_px * s,
        );
        draw_labelled_box(&mut small, &ib, &b.label, b.colour);
    }
    let mut out = RgbImage::from_pixel(fw + 4 + map.width(), h, Rgb([20, 20, 20]));
    image::imageops::overlay(&mut out, &small, 0, 0);
    image::imageops::overlay(&mut out, map, (fw + 4) as i64, 0);
    out
}

/// An animated GIF written frame by frame (so a long clip is never held in memory whole) to a
/// temporary file renamed into place by [`GifWriter::finish`]; dropped unfinished (an error on
/// the way), it removes the temporary file.
pub struct GifWriter {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    encoder: Option<image::codecs::gif::GifEncoder<std::io::BufWriter<std::fs::File>>>,
    delay_ms: u32,
    size: Option<(u32, u32)>,
    frames: usize,
}

impl GifWriter {
    /// A looping GIF at `fps` frames per second.
    pub fn create(path: &Path, fps: f64) -> std::io::Result<GifWriter> {
        use image::codecs::gif::{GifEncoder, Repeat};
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let tmp = path.with_extension("gif.tmp.partial");
        let file = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        let mut encoder = GifEncoder::new_with_speed(file, 30);
        let mut w = GifWriter {
            path: path.to_path_buf(),
            tmp,
            encoder: None,
            delay_ms: (1000.0 / fps.max(0.1)).round() as u32,
            size: None,
            frames: 0,
        };
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        w.encoder = Some(encoder);
        Ok(w)
    }

    /// Appends a frame; every frame must have the first one's size.
    pub fn add(&mut self, frame: &RgbImage) -> std::io::Result<()> {
        use image::{Delay, Frame};
        let dims = frame.dimensions();
        if *self.size.get_or_insert(dims) != dims {
            return Err(std::io::Error::other(format!(
                "frame {} is {}x{}, the first was {}x{}",
                self.frames + 1,
                dims.0,
                dims.1,
                self.size.map_or(0, |s| s.0),
                self.size.map_or(0, |s| s.1)
            )));
        }
        let rgba = image::DynamicImage::ImageRgb8(frame.clone()).to_rgba8();
        let enc = self
            .encoder
            .as_mut()
            .ok_or_else(|| std::io::Error::other("GIF already finished"))?;
        enc.encode_frame(Frame::from_parts(
            rgba,
            0,
            0,
            Delay::from_numer_denom_ms(self.delay_ms, 1),
        ))
        .map_err(|e| std::io::Error::other(e.to_string()))?;
        self.frames += 1;
        Ok(())
    }

    /// Flushes the file and renames it into place.
    pub fn finish(mut self) -> std::io::Result<()> {
        drop(self.encoder.take());
        std::fs::rename(&self.tmp, &self.path)
    }
}

impl Drop for GifWriter {
    fn drop(&mut self) {
        if self.encoder.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `frames` as an animated GIF at `fps` (looping), atomically.
pub fn write_gif(path: &Path, frames: &[RgbImage], fps: f64) -> std::io::Result<()> {
    let mut w = GifWriter::create(path, fps)?;
    for f in frames {
        w.add(f)?;
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pitch_points_land_where_expected() {
        let p = MinimapParams::default();
        let img = pitch_image(&p);
        assert_eq!(img.height(), 360);
        let aspect = img.width() as f64 / img.height() as f64;
        assert!((aspect - 113.0 / 76.0).abs() < 0.01, "{aspect}");
        // The centre spot maps to the image centre; a corner flag inside the margin.
        let c = to_minimap(0.0, 0.0, &p);
        assert!((c[0] - img.width() as f64 / 2.0).abs() < 1.0);
        assert!((c[1] - 180.0).abs() < 1.0);
        let corner = to_minimap(-52.5, -34.0, &p);
        assert!((corner[0] - 4.0 * 360.0 / 76.0).abs() < 0.01);
        // The touchline is drawn white there.
        let q = to_minimap(0.0, -34.0, &p);
        let px = img.get_pixel(q[0] as u32 + 20, q[1].round() as u32);
        assert!(px.0.iter().all(|&v| v > 150), "{px:?}");
    }

    #[test]
    fn dots_are_drawn_in_their_colour_and_gt_faint() {
        let p = MinimapParams::default();
        let dots = [
            MinimapDot {
                x_m: 20.0,
                y_m: 10.0,
                colour: Rgb([255, 0, 0]),
                label: Some("7".into()),
                faint: false,
            },
            MinimapDot {
                x_m: -20.0,
                y_m: 10.0,
                colour: Rgb([255, 0, 0]),
                label: None,
                faint: true,
            },
        ];
        let img = draw_minimap(&dots, &p);
        let a = to_minimap(20.0, 10.0, &p);
        assert_eq!(img.get_pixel(a[0] as u32, a[1] as u32).0, [255, 0, 0]);
        // The faint ring leaves its centre as grass.
        let b = to_minimap(-20.0, 10.0, &p);
        let centre = img.get_pixel(b[0] as u32, b[1] as u32).0;
        assert!(centre[1] > centre[0], "{centre:?}");
    }

    #[test]
    fn gif_is_written_atomically_and_decodes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b.gif");
        let frames = vec![RgbImage::from_pixel(8, 6, Rgb([200, 0, 0])); 3];
        write_gif(&path, &frames, 12.5).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..3], b"GIF");
        assert!(!dir.path().join("a/b.gif.tmp.partial").exists());
        let bad = vec![RgbImage::new(8, 6), RgbImage::new(4, 4)];
        let e = write_gif(&dir.path().join("c.gif"), &bad, 25.0).unwrap_err();
        assert!(e.to_string().contains("frame 2 is 4x4"), "{e}");
        // The failed one leaves neither the GIF nor its temporary file.
        assert!(!dir.path().join("c.gif").exists());
        assert!(!dir.path().join("c.gif.tmp.partial").exists());
    }
}
