//! A floating-point canvas and anti-aliased 2-D primitives (filled capsules and convex
//! polygons with coverage from the signed distance), drawn into RGBA patches that are then
//! composited, so that a figure can be motion-blurred as a whole and its extent measured.

use super::scene::Rgb;

/// A pixel box (x0, y0, x1, y1), half-open.
pub type PixelBox = (i64, i64, i64, i64);

/// An RGB image with components in [0, 1].
#[derive(Debug, Clone)]
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pub px: Vec<Rgb>,
}

impl Canvas {
    pub fn new(width: usize, height: usize) -> Self {
        Canvas {
            width,
            height,
            px: vec![[0.0; 3]; width * height],
        }
    }

    /// Composites a patch (premultiplied RGBA) at its offset.
    pub fn composite(&mut self, p: &Patch) {
        for py in 0..p.height {
            let y = p.y0 + py as i64;
            if y < 0 || y >= self.height as i64 {
                continue;
            }
            for px in 0..p.width {
                let x = p.x0 + px as i64;
                if x < 0 || x >= self.width as i64 {
                    continue;
                }
                let s = p.px[py * p.width + px];
                if s[3] <= 0.0 {
                    continue;
                }
                let d = &mut self.px[y as usize * self.width + x as usize];
                for c in 0..3 {
                    d[c] = s[c] + d[c] * (1.0 - s[3]);
                }
            }
        }
    }

    /// 8-bit RGB bytes.
    pub fn to_rgb8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.px.len() * 3);
        for p in &self.px {
            for c in p {
                out.push((c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
            }
        }
        out
    }
}

/// A premultiplied RGBA patch placed at (x0, y0) in the canvas.
#[derive(Debug, Clone)]
pub struct Patch {
    pub x0: i64,
    pub y0: i64,
    pub width: usize,
    pub height: usize,
    pub px: Vec<[f32; 4]>,
}

impl Patch {
    /// An empty patch covering the pixel box [x0, x1) x [y0, y1).
    pub fn new(x0: i64, y0: i64, x1: i64, y1: i64) -> Self {
        let width = (x1 - x0).max(0) as usize;
        let height = (y1 - y0).max(0) as usize;
        Patch {
            x0,
            y0,
            width,
            height,
            px: vec![[0.0; 4]; width * height],
        }
    }

    /// Paints `colour` with coverage `alpha` over pixel (x, y) in canvas coordinates.
    #[inline]
    pub fn paint(&mut self, x: i64, y: i64, colour: Rgb, alpha: f32) {
        if alpha <= 0.0 {
            return;
        }
        let (lx, ly) = (x - self.x0, y - self.y0);
        if lx < 0 || ly < 0 || lx >= self.width as i64 || ly >= self.height as i64 {
            return;
        }
        let d = &mut self.px[ly as usize * self.width + lx as usize];
        let a = alpha.min(1.0);
        for c in 0..3 {
            d[c] = colour[c] * a + d[c] * (1.0 - a);
        }
        d[3] = a + d[3] * (1.0 - a);
    }

    /// A capsule from (x0, y0) with radius r0 to (x1, y1) with radius r1, shaded across its
    /// width (lit from `light` in [-1, 1], the side towards which it is brighter).
    #[allow(clippy::too_many_arguments)]
    pub fn capsule(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        r0: f64,
        r1: f64,
        colour: Rgb,
        shade: f32,
        light: f64,
    ) {
        let rmax = r0.max(r1);
        let bx0 = (a.0.min(b.0) - rmax - 1.0).floor() as i64;
        let bx1 = (a.0.max(b.0) + rmax + 1.0).ceil() as i64;
        let by0 = (a.1.min(b.1) - rmax - 1.0).floor() as i64;
        let by1 = (a.1.max(b.1) + rmax + 1.0).ceil() as i64;
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let (nx, ny) = if len2 > 1e-12 {
            let l = len2.sqrt();
            (-dy / l, dx / l)
        } else {
            (1.0, 0.0)
        };
        for y in by0.max(self.y0)..by1.min(self.y0 + self.height as i64) {
            for x in bx0.max(self.x0)..bx1.min(self.x0 + self.width as i64) {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let t = if len2 > 1e-12 {
                    (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
                let r = r0 + (r1 - r0) * t;
                let d = ((px - cx).powi(2) + (py - cy).powi(2)).sqrt();
                let cov = (r - d + 0.5).clamp(0.0, 1.0) as f32;
                if cov <= 0.0 {
                    continue;
                }
                // Across-offset in [-1, 1] for shading.
                let across = if r > 1e-9 {
                    ((px - cx) * nx + (py - cy) * ny) / r
                } else {
                    0.0
                };
                let lit = 1.0 - shade * (0.5 - 0.5 * (across * light).clamp(-1.0, 1.0)) as f32;
                self.paint(
                    x,
                    y,
                    [colour[0] * lit, colour[1] * lit, colour[2] * lit],
                    cov,
                );
            }
        }
    }

    /// A filled convex polygon (vertices in order), with a vertical shading gradient.
    pub fn polygon(&mut self, pts: &[(f64, f64)], colour: Rgb, alpha: f32) {
        if pts.len() < 3 {
            return;
        }
        let bx0 = pts
            .iter()
            .map(|p| p.0)
            .fold(f64::INFINITY, f64::min)
            .floor() as i64
            - 1;
        let bx1 = pts
            .iter()
            .map(|p| p.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64
            + 1;
        let by0 = pts
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min)
            .floor() as i64
            - 1;
        let by1 = pts
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64
            + 1;
        // Orientation, so that inside distances are positive.
        let area: f64 = (0..pts.len())
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum();
        let sign = if area >= 0.0 { 1.0 } else { -1.0 };
        for y in by0.max(self.y0)..by1.min(self.y0 + self.height as i64) {
            for x in bx0.max(self.x0)..bx1.min(self.x0 + self.width as i64) {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let mut inside = f64::INFINITY;
                for i in 0..pts.len() {
                    let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                    let (ex, ey) = (b.0 - a.0, b.1 - a.1);
                    let l = (ex * ex + ey * ey).sqrt();
                    if l < 1e-12 {
                        continue;
                    }
                    let d = sign * (ex * (py - a.1) - ey * (px - a.0)) / l;
                    inside = inside.min(d);
                }
                let cov = (inside + 0.5).clamp(0.0, 1.0) as f32 * alpha;
                self.paint(x, y, colour, cov);
            }
        }
    }

    /// Multiplies the patch's colours by `k` per channel (opacity unchanged): a figure in a
    /// shadow.
    pub fn darken(&mut self, k: [f32; 3]) {
        for px in self.px.iter_mut() {
            for c in 0..3 {
                px[c] *= k[c];
            }
        }
    }

    /// Scales the whole patch's opacity by `k` (premultiplied: colour and alpha alike).
    pub fn fade(&mut self, k: f32) {
        for px in self.px.iter_mut() {
            for v in px.iter_mut() {
                *v *= k;
            }
        }
    }

    /// Blurs the patch along a direction (dx, dy) in pixels (a box filter of that length),
    /// as a moving figure looks during the exposure.
    pub fn motion_blur(&mut self, dx: f64, dy: f64) {
        let len = (dx * dx + dy * dy).sqrt();
        let taps = len.round() as usize;
        if taps < 2 {
            return;
        }
        let src = self.px.clone();
        let (sx, sy) = (dx / taps as f64, dy / taps as f64);
        for y in 0..self.height {
            for x in 0..self.width {
                let mut acc = [0.0f32; 4];
                for k in 0..taps {
                    let o = k as f64 - (taps as f64 - 1.0) / 2.0;
                    let xx = (x as f64 + o * sx).round() as i64;
                    let yy = (y as f64 + o * sy).round() as i64;
                    if xx < 0 || yy < 0 || xx >= self.width as i64 || yy >= self.height as i64 {
                        continue;
                    }
                    let s = src[yy as usize * self.width + xx as usize];
                    for c in 0..4 {
                        acc[c] += s[c];
                    }
                }
                let n = taps as f32;
                self.px[y * self.width + x] = [acc[0] / n, acc[1] / n, acc[2] / n, acc[3] / n];
            }
        }
    }

    /// The tight pixel box (x0, y0, x1, y1), canvas coordinates, of pixels with alpha above
    /// `threshold`; `None` when empty.
    pub fn extent(&self, threshold: f32) -> Option<PixelBox> {
        let mut b: Option<PixelBox> = None;
        for y in 0..self.height {
            for x in 0..self.width {
                if self.px[y * self.width + x][3] > threshold {
                    let (gx, gy) = (self.x0 + x as i64, self.y0 + y as i64);
                    b = Some(match b {
                        None => (gx, gy, gx + 1, gy + 1),
                        Some((a, c, d, e)) => (a.min(gx), c.min(gy), d.max(gx + 1), e.max(gy + 1)),
                    });
                }
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_coverage_and_extent() {
        let mut p = Patch::new(0, 0, 40, 40);
        p.capsule(
            (10.0, 10.0),
            (10.0, 30.0),
            3.0,
            3.0,
            [1.0, 0.0, 0.0],
            0.0,
            0.0,
        );
        let e = p.extent(0.5).unwrap();
        assert_eq!(e, (7, 7, 13, 33));
        // Fully inside: opaque; far away: empty.
        assert!((p.px[20 * 40 + 10][3] - 1.0).abs() < 1e-6);
        assert_eq!(p.px[20 * 40 + 30][3], 0.0);
        let mut c = Canvas::new(40, 40);
        c.composite(&p);
        assert!(c.px[20 * 40 + 10][0] > 0.99);
    }

    #[test]
    fn polygon_fills_a_square_with_either_orientation() {
        for pts in [
            vec![(5.0, 5.0), (15.0, 5.0), (15.0, 15.0), (5.0, 15.0)],
            vec![(5.0, 5.0), (5.0, 15.0), (15.0, 15.0), (15.0, 5.0)],
        ] {
            let mut p = Patch::new(0, 0, 20, 20);
            p.polygon(&pts, [0.0, 1.0, 0.0], 1.0);
            assert_eq!(p.extent(0.5).unwrap(), (5, 5, 15, 15));
        }
    }
}
