//! The static world of a clip, rendered per pixel: grass with mowing stripes, a lighting
//! gradient, a stadium shadow edge and worn patches; 12 cm anti-aliased white markings;
//! advertising boards; stands with a crowd; roof and sky.
//!
//! Each pixel's ray (lens distortion removed) is intersected with the ground, the boards and
//! the stands; markings come from the exact distance of the ground point to the pitch model,
//! with coverage from the pixel's footprint on the ground.

use nalgebra::{Matrix3, Vector3};

use super::scene::{Rgb, SceneParams};
use crate::geom::undistort_radial;
use crate::geom::Camera;
use crate::pitch::{self, ClassGeometry, PitchClass};
use crate::rng::Rng;

/// Half width of a marking line, metres (12 cm lines).
pub const LINE_HALF_WIDTH_M: f64 = 0.06;
/// Grass extends this far beyond the touchlines and goal lines before the boards.
const SURROUND_Y_M: f64 = 4.0;
const SURROUND_X_M: f64 = 4.5;
const BOARD_HEIGHT_M: f64 = 0.9;

/// Hash of integer coordinates to [0, 1).
#[inline]
pub fn hash2(x: i64, y: i64, seed: u64) -> f64 {
    let mut h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ seed.wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 33;
    h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
    h ^= h >> 33;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// Smooth value noise in [0, 1) with unit cells.
fn value_noise(x: f64, y: f64, seed: u64) -> f64 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let (xi, yi) = (xi as i64, yi as i64);
    let a = hash2(xi, yi, seed);
    let b = hash2(xi + 1, yi, seed);
    let c = hash2(xi, yi + 1, seed);
    let d = hash2(xi + 1, yi + 1, seed);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// One ground marking primitive.
#[derive(Debug, Clone, Copy)]
enum Mark {
    Segment {
        ax: f64,
        ay: f64,
        bx: f64,
        by: f64,
    },
    Arc {
        cx: f64,
        cy: f64,
        r: f64,
        a0: f64,
        a1: f64,
    },
    Spot {
        cx: f64,
        cy: f64,
        r: f64,
    },
}

impl Mark {
    /// Distance and the unit direction from the nearest marking point to (x, y).
    fn distance_normal(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (qx, qy) = match *self {
            Mark::Segment { ax, ay, bx, by } => {
                let (dx, dy) = (bx - ax, by - ay);
                let t = (((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                (ax + t * dx, ay + t * dy)
            }
            Mark::Arc { cx, cy, r, a0, a1 } => {
                let mut a = (y - cy).atan2(x - cx);
                while a < a0 {
                    a += std::f64::consts::TAU;
                }
                while a >= a0 + std::f64::consts::TAU {
                    a -= std::f64::consts::TAU;
                }
                if a > a1 {
                    // Nearer end of the arc.
                    let e0 = (cx + r * a0.cos(), cy + r * a0.sin());
                    let e1 = (cx + r * a1.cos(), cy + r * a1.sin());
                    if (x - e0.0).powi(2) + (y - e0.1).powi(2)
                        <= (x - e1.0).powi(2) + (y - e1.1).powi(2)
                    {
                        e0
                    } else {
                        e1
                    }
                } else {
                    (cx + r * a.cos(), cy + r * a.sin())
                }
            }
            Mark::Spot { cx, cy, r } => {
                let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
                if d <= r || d == 0.0 {
                    return (0.0, 1.0, 0.0);
                }
                (cx + (x - cx) * r / d, cy + (y - cy) * r / d)
            }
        };
        let (dx, dy) = (x - qx, y - qy);
        let d = (dx * dx + dy * dy).sqrt();
        if d < 1e-12 {
            (0.0, 1.0, 0.0)
        } else {
            (d, dx / d, dy / d)
        }
    }

    fn distance(&self, x: f64, y: f64) -> f64 {
        match *self {
            Mark::Segment { ax, ay, bx, by } => {
                let (dx, dy) = (bx - ax, by - ay);
                let l2 = dx * dx + dy * dy;
                let t = (((x - ax) * dx + (y - ay) * dy) / l2).clamp(0.0, 1.0);
                ((x - ax - t * dx).powi(2) + (y - ay - t * dy).powi(2)).sqrt()
            }
            Mark::Arc { cx, cy, r, a0, a1 } => {
                let (dx, dy) = (x - cx, y - cy);
                let mut a = dy.atan2(dx);
                // Bring the angle into [a0, a0 + 2 pi).
                while a < a0 {
                    a += std::f64::consts::TAU;
                }
                while a >= a0 + std::f64::consts::TAU {
                    a -= std::f64::consts::TAU;
                }
                if a <= a1 {
                    ((dx * dx + dy * dy).sqrt() - r).abs()
                } else {
                    let e0 =
                        ((x - cx - r * a0.cos()).powi(2) + (y - cy - r * a0.sin()).powi(2)).sqrt();
                    let e1 =
                        ((x - cx - r * a1.cos()).powi(2) + (y - cy - r * a1.sin()).powi(2)).sqrt();
                    e0.min(e1)
                }
            }
            Mark::Spot { cx, cy, r } => (((x - cx).powi(2) + (y - cy).powi(2)).sqrt() - r).max(0.0),
        }
    }
}

/// Ground markings with a 1 m grid index of the primitives near each cell.
struct Markings {
    marks: Vec<Mark>,
    cells: Vec<Vec<u8>>,
}

const GRID_X0: f64 = -60.0;
const GRID_Y0: f64 = -42.0;
const GRID_W: usize = 120;
const GRID_H: usize = 84;

impl Markings {
    fn new() -> Self {
        let mut marks = Vec::new();
        for c in PitchClass::ALL {
            if c.is_goal() {
                continue;
            }
            match c.geometry() {
                ClassGeometry::Segment { from, to } => marks.push(Mark::Segment {
                    ax: from.x_m,
                    ay: from.y_m,
                    bx: to.x_m,
                    by: to.y_m,
                }),
                ClassGeometry::Arc {
                    cx_m,
                    cy_m,
                    radius_m,
                    start_rad,
                    end_rad,
                } => marks.push(Mark::Arc {
                    cx: cx_m,
                    cy: cy_m,
                    r: radius_m,
                    a0: start_rad,
                    a1: end_rad,
                }),
            }
        }
        let spot = pitch::HALF_LENGTH_M - pitch::PENALTY_MARK_DISTANCE_M;
        for cx in [-spot, 0.0, spot] {
            marks.push(Mark::Spot {
                cx,
                cy: 0.0,
                r: 0.11,
            });
        }
        let mut cells = vec![Vec::new(); GRID_W * GRID_H];
        for gy in 0..GRID_H {
            for gx in 0..GRID_W {
                let (cx, cy) = (GRID_X0 + gx as f64 + 0.5, GRID_Y0 + gy as f64 + 0.5);
                for (k, m) in marks.iter().enumerate() {
                    // Cell half-diagonal 0.71 m plus the widest anti-aliasing reach.
                    if m.distance(cx, cy) < 0.71 + 0.6 {
                        cells[gy * GRID_W + gx].push(k as u8);
                    }
                }
            }
        }
        Markings { marks, cells }
    }

    /// Distance to the nearest marking and the unit direction away from it.
    fn nearest(&self, x: f64, y: f64) -> Option<(f64, f64, f64)> {
        let gx = (x - GRID_X0).floor();
        let gy = (y - GRID_Y0).floor();
        if gx < 0.0 || gy < 0.0 || gx >= GRID_W as f64 || gy >= GRID_H as f64 {
            return None;
        }
        self.cells[gy as usize * GRID_W + gx as usize]
            .iter()
            .map(|&k| self.marks[k as usize].distance_normal(x, y))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}

/// Per-clip look of the stadium.
pub struct Stadium {
    markings: Markings,
    grass: Rgb,
    stripe_width_m: f64,
    stripe_along_x: bool,
    stripe_contrast: f64,
    stripe_offset_m: f64,
    light_gradient: (f64, f64),
    /// Shadow half-plane: points with (x, y) . n > c are shadowed.
    shadow: Option<((f64, f64), f64, f64)>,
    wear: f64,
    line_colour: Rgb,
    line_alpha: f32,
    boards: Vec<Rgb>,
    board_len_m: f64,
    seed: u64,
    /// Patchiness lattice: value noise at 3 m cells, sampled every 0.5 m over the grass.
    patches: Vec<f32>,
}

const PATCH_X0: f64 = -60.0;
const PATCH_Y0: f64 = -45.0;
const PATCH_STEP: f64 = 0.5;
const PATCH_W: usize = 241;
const PATCH_H: usize = 181;

fn hsv(h_deg: f64, s: f64, v: f64) -> Rgb {
    let c = v * s;
    let hp = (h_deg / 60.0).rem_euclid(6.0);
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [(r + m) as f32, (g + m) as f32, (b + m) as f32]
}

impl Stadium {
    pub fn draw(r: &mut Rng, p: &SceneParams) -> Stadium {
        let grass = hsv(
            r.range(p.grass_hue_deg.0, p.grass_hue_deg.1),
            r.range(0.45, 0.62),
            r.range(p.grass_value.0, p.grass_value.1),
        );
        let shadow = if r.chance(p.shadow_p) {
            // An edge roughly along the pitch, from the far stand's roof.
            let ang = r.range(-0.35, 0.35) + std::f64::consts::FRAC_PI_2;
            let n = (ang.cos(), ang.sin());
            Some((
                n,
                r.range(-25.0, 15.0),
                r.range(p.shadow_strength.0, p.shadow_strength.1),
            ))
        } else {
            None
        };
        let board_choices: [Rgb; 8] = [
            [0.10, 0.45, 0.20],
            [0.92, 0.92, 0.92],
            [0.10, 0.20, 0.60],
            [0.75, 0.10, 0.12],
            [0.95, 0.80, 0.10],
            [0.05, 0.05, 0.08],
            [0.15, 0.55, 0.25],
            [0.95, 0.95, 0.95],
        ];
        let boards = (0..24).map(|_| *r.pick(&board_choices)).collect();
        let seed = r.next_u64();
        let patches = (0..PATCH_H)
            .flat_map(|j| {
                (0..PATCH_W).map(move |i| {
                    let (x, y) = (
                        PATCH_X0 + i as f64 * PATCH_STEP,
                        PATCH_Y0 + j as f64 * PATCH_STEP,
                    );
                    value_noise(x / 3.0, y / 3.0, seed ^ 7) as f32
                })
            })
            .collect();
        Stadium {
            markings: Markings::new(),
            grass,
            stripe_width_m: r.range(4.5, 7.0),
            stripe_along_x: r.chance(0.8),
            stripe_contrast: r.range(p.stripe_contrast.0, p.stripe_contrast.1),
            stripe_offset_m: r.range(0.0, 5.0),
            light_gradient: (r.range(-0.06, 0.06), r.range(-0.06, 0.06)),
            shadow,
            wear: r.range(0.2, 0.6),
            line_colour: {
                let w = r.range(p.line_white.0, p.line_white.1) as f32;
                [w, w, w * 0.98]
            },
            line_alpha: r.range(p.line_alpha.0, p.line_alpha.1) as f32,
            boards,
            board_len_m: r.range(6.0, 12.0),
            seed,
            patches,
        }
    }

    /// Bilinear lookup of the patchiness lattice.
    fn patchiness(&self, x: f64, y: f64) -> f64 {
        let fx = ((x - PATCH_X0) / PATCH_STEP).clamp(0.0, (PATCH_W - 2) as f64);
        let fy = ((y - PATCH_Y0) / PATCH_STEP).clamp(0.0, (PATCH_H - 2) as f64);
        let (ix, iy) = (fx as usize, fy as usize);
        let (tx, ty) = ((fx - ix as f64) as f32, (fy - iy as f64) as f32);
        let at = |i: usize, j: usize| self.patches[j * PATCH_W + i];
        let top = at(ix, iy) * (1.0 - tx) + at(ix + 1, iy) * tx;
        let bottom = at(ix, iy + 1) * (1.0 - tx) + at(ix + 1, iy + 1) * tx;
        (top * (1.0 - ty) + bottom * ty) as f64
    }

    /// Grass colour at a ground point (before markings).
    fn grass_at(&self, x: f64, y: f64) -> Rgb {
        let along = if self.stripe_along_x { x } else { y };
        let stripe = ((along + self.stripe_offset_m) / self.stripe_width_m).floor() as i64;
        let mut k = 1.0
            + if stripe % 2 == 0 {
                self.stripe_contrast
            } else {
                -self.stripe_contrast
            } * 0.5;
        k *= 1.0 + self.light_gradient.0 * x / 52.5 + self.light_gradient.1 * y / 34.0;
        // Fine texture at 10 cm and patchy variation at 3 m.
        k *= 0.97
            + 0.06
                * hash2(
                    (x * 10.0).floor() as i64,
                    (y * 10.0).floor() as i64,
                    self.seed,
                );
        k *= 0.93 + 0.14 * self.patchiness(x, y);
        let mut c = [
            self.grass[0] * k as f32,
            self.grass[1] * k as f32,
            self.grass[2] * k as f32,
        ];
        // Wear in the goal mouths and the centre.
        let mouth = ((x.abs() - 49.0).abs() / 4.0).max(y.abs() / 6.0);
        let centre = (x * x + y * y).sqrt() / 6.0;
        let near = (1.0 - mouth.min(centre)).max(0.0);
        if near > 0.0 {
            let w = (near * self.wear * (0.3 + value_noise(x * 1.5, y * 1.5, self.seed ^ 11)))
                .min(0.8) as f32;
            let soil = [0.42f32, 0.36, 0.22];
            for i in 0..3 {
                c[i] = c[i] * (1.0 - w) + soil[i] * c[1].max(0.2) * 1.6 * w;
            }
        }
        if let Some(k) = self.shadow_at(x, y) {
            c = [c[0] * k[0], c[1] * k[1], c[2] * k[2]];
        }
        c
    }

    /// The colour factor of the stadium shadow at pitch point (x, y) (None: in the light).
    /// Athletes standing there are darkened by it too.
    pub fn shadow_at(&self, x: f64, y: f64) -> Option<[f32; 3]> {
        let ((nx, ny), off, strength) = self.shadow?;
        (x * nx + y * ny > off).then(|| {
            let s = (1.0 - strength) as f32;
            [s * 0.97, s, s * 1.02]
        })
    }

    fn crowd_at(&self, u: f64, v: f64) -> Rgb {
        // Seats of 0.5 x 0.8 m; most taken by a person: a head above a body in muted clothes.
        let (cu, cv) = ((u / 0.5).floor() as i64, (v / 0.8).floor() as i64);
        let (fu, fv) = ((u / 0.5).fract().abs(), (v / 0.8).fract().abs());
        let h = hash2(cu, cv, self.seed ^ 99);
        let shade = (0.6 + 0.4 * hash2(cu, cv, self.seed ^ 98)) as f32;
        let dark = (0.30 + 0.35 * (-v / 25.0).exp()) as f32;
        let seat: Rgb = [0.22, 0.22, 0.26];
        let c: Rgb = if h < 0.8 {
            let head = ((fu - 0.5).powi(2) + (fv - 0.72).powi(2)).sqrt() < 0.18;
            let body = (0.2..0.8).contains(&fu) && fv < 0.58;
            if head {
                [0.75, 0.58, 0.45]
            } else if body {
                let k = (h / 0.8 * 7.0) as usize;
                [
                    [0.7, 0.15, 0.15],
                    [0.85, 0.85, 0.85],
                    [0.12, 0.12, 0.16],
                    [0.2, 0.3, 0.6],
                    [0.55, 0.45, 0.35],
                    [0.8, 0.7, 0.25],
                    [0.35, 0.35, 0.38],
                ][k.min(6)]
            } else {
                seat
            }
        } else {
            seat
        };
        [
            c[0] * shade * dark,
            c[1] * shade * dark,
            c[2] * shade * dark,
        ]
    }

    fn board_at(&self, s: f64, z: f64) -> Rgb {
        let k =
            ((s / self.board_len_m).floor() as i64).rem_euclid(self.boards.len() as i64) as usize;
        let base = self.boards[k];
        // A "logo" block in the middle of each panel, in a contrasting tone.
        let fs = (s / self.board_len_m).fract();
        let fz = -z / BOARD_HEIGHT_M;
        if (0.2..0.8).contains(&fs) && (0.25..0.75).contains(&fz) {
            let l = 0.3 * base[0] + 0.59 * base[1] + 0.11 * base[2];
            if l > 0.5 {
                [0.1, 0.15, 0.5]
            } else {
                [0.95, 0.95, 0.95]
            }
        } else {
            base
        }
    }

    /// Renders the static world seen by `cam` into a `width x height` buffer, rows in parallel.
    pub fn render(&self, cam: &Camera, width: usize, height: usize) -> Vec<Rgb> {
        use rayon::prelude::*;
        let rt: Matrix3<f64> = cam.rotation().transpose();
        let c = Vector3::from(cam.position_meters);
        let (fx, fy) = (cam.x_focal_length, cam.y_focal_length);
        let (cx, cy) = (cam.principal_point[0], cam.principal_point[1]);
        let k = cam.radial_distortion;
        // Undistortion is radial: a table of the factor over r^2 replaces the per-pixel
        // iteration (interpolation error far below a pixel).
        let r2_max = ((cx.max(width as f64 - cx) + 1.0) / fx).powi(2)
            + ((cy.max(height as f64 - cy) + 1.0) / fy).powi(2);
        const N: usize = 4096;
        let table: Vec<f64> = (0..=N)
            .map(|i| {
                let r = (r2_max * i as f64 / N as f64).sqrt();
                if r == 0.0 {
                    1.0
                } else {
                    undistort_radial(r, 0.0, &k).0 / r
                }
            })
            .collect();
        let factor = |r2: f64| -> f64 {
            let t = (r2 / r2_max * N as f64).min(N as f64 - 1e-9);
            let i = t as usize;
            let f = t - i as f64;
            table[i] * (1.0 - f) + table[i + 1] * f
        };
        let distorted = k.iter().any(|v| *v != 0.0);
        let mut out = vec![[0.0f32; 3]; width * height];
        out.par_chunks_mut(width).enumerate().for_each(|(v, row)| {
            for (u, px) in row.iter_mut().enumerate() {
                let (xd, yd) = ((u as f64 + 0.5 - cx) / fx, (v as f64 + 0.5 - cy) / fy);
                let g = if distorted {
                    factor(xd * xd + yd * yd)
                } else {
                    1.0
                };
                let (xn, yn) = (xd * g, yd * g);
                let d = rt * Vector3::new(xn, yn, 1.0);
                // Rays one pixel right and one pixel down, for the line coverage.
                let ray = |du: f64, dv: f64| {
                    let (xd, yd) = (
                        (u as f64 + 0.5 + du - cx) / fx,
                        (v as f64 + 0.5 + dv - cy) / fy,
                    );
                    let g = if distorted {
                        factor(xd * xd + yd * yd)
                    } else {
                        1.0
                    };
                    rt * Vector3::new(xd * g, yd * g, 1.0)
                };
                *px = self.shade_ray(&c, &d, &ray);
            }
        });
        out
    }

    fn shade_ray(
        &self,
        c: &Vector3<f64>,
        d: &Vector3<f64>,
        ray: &dyn Fn(f64, f64) -> Vector3<f64>,
    ) -> Rgb {
        let grass_x = pitch::HALF_LENGTH_M + SURROUND_X_M;
        let grass_y = pitch::HALF_WIDTH_M + SURROUND_Y_M;
        if d.z > 1e-9 {
            let t = -c.z / d.z;
            let (x, y) = (c.x + t * d.x, c.y + t * d.y);
            if x.abs() <= grass_x && y.abs() <= grass_y + 6.0 && y > -grass_y {
                let mut col = self.grass_at(x, y);
                if let Some((dist, nx, ny)) = self.markings.nearest(x, y).filter(|n| n.0 < 1.0) {
                    // Coverage from the distance's change per pixel across the line: the ground
                    // Jacobian applied to the line normal (right for any viewing angle).
                    let ground = |r: Vector3<f64>| -> Option<(f64, f64)> {
                        (r.z > 1e-9).then(|| {
                            let t = -c.z / r.z;
                            (c.x + t * r.x, c.y + t * r.y)
                        })
                    };
                    let per_px = match (ground(ray(1.0, 0.0)), ground(ray(0.0, 1.0))) {
                        (Some(a), Some(b)) => {
                            let du = (a.0 - x) * nx + (a.1 - y) * ny;
                            let dv = (b.0 - x) * nx + (b.1 - y) * ny;
                            (du * du + dv * dv).sqrt().max(1e-4)
                        }
                        _ => 1.0,
                    };
                    let cov = ((LINE_HALF_WIDTH_M - dist) / per_px + 0.5).clamp(0.0, 1.0) as f32
                        * self.line_alpha;
                    if cov > 0.0 {
                        for (c, l) in col.iter_mut().zip(self.line_colour) {
                            *c = *c * (1.0 - cov) + l * cov;
                        }
                    }
                }
                return col;
            }
        }
        // Boards: far side (y = -grass_y) and behind the goals (x = +-grass_x).
        let mut best: Option<(f64, Rgb)> = None;
        let mut consider = |t: f64, col: Rgb| {
            if t > 0.0 && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, col));
            }
        };
        if d.y < -1e-9 {
            let t = (-grass_y - c.y) / d.y;
            let (x, z) = (c.x + t * d.x, c.z + t * d.z);
            if x.abs() <= grass_x && (-BOARD_HEIGHT_M..=0.0).contains(&z) {
                consider(t, self.board_at(x + 100.0, z));
            }
        }
        for side in [-1.0, 1.0] {
            if d.x * side > 1e-9 {
                let t = (side * grass_x - c.x) / d.x;
                let (y, z) = (c.y + t * d.y, c.z + t * d.z);
                if y.abs() <= grass_y && (-BOARD_HEIGHT_M..=0.0).contains(&z) {
                    consider(t, self.board_at(y + 300.0 + side * 50.0, z));
                }
            }
        }
        if let Some((_, col)) = best {
            return col;
        }
        // Stands: planes rising at 30 degrees behind the boards, up to 30 m high.
        let slope = 30f64.to_radians().tan();
        let far = {
            // z = -BOARD - slope * (-(y + grass_y + 1))  for y <= -(grass_y + 1)
            let y0 = -(grass_y + 1.0);
            let den = d.z - slope * d.y;
            if den.abs() > 1e-12 {
                let t = (-BOARD_HEIGHT_M + slope * (c.y - y0) - c.z) / den;
                let (x, y, z) = (c.x + t * d.x, c.y + t * d.y, c.z + t * d.z);
                (t > 0.0 && y <= y0 && z >= -30.0 && x.abs() <= grass_x + 20.0).then_some((
                    t,
                    x,
                    y0 - y,
                ))
            } else {
                None
            }
        };
        if let Some((_, x, s)) = far {
            return self.crowd_at(x, s);
        }
        for side in [-1.0, 1.0] {
            // z = -BOARD - slope * side * (x - x0)  for side * (x - x0) >= 0
            let x0 = side * (grass_x + 1.0);
            let den = d.z + slope * side * d.x;
            if den.abs() > 1e-12 {
                let t = -(c.z + slope * side * (c.x - x0) + BOARD_HEIGHT_M) / den;
                let (x, y, z) = (c.x + t * d.x, c.y + t * d.y, c.z + t * d.z);
                if t > 0.0 && (x - x0) * side >= 0.0 && z >= -30.0 && y.abs() <= grass_y + 20.0 {
                    return self.crowd_at(y, (x - x0).abs());
                }
            }
        }
        if d.z > 1e-9 {
            // Ground outside the stands' reach: the running track or surround.
            return [0.30, 0.28, 0.26];
        }
        // Roof and sky.
        [0.16, 0.17, 0.20]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(m: &Markings, x: f64, y: f64) -> f64 {
        m.nearest(x, y).map_or(f64::INFINITY, |n| n.0)
    }

    #[test]
    fn marking_distance_matches_the_model() {
        let m = Markings::new();
        assert!(dist(&m, 0.0, 20.0) < 1e-9); // middle line
        assert!(dist(&m, 9.15, 0.0) < 1e-9); // centre circle
        assert!(dist(&m, -36.0, 5.0) < 1e-9); // left penalty area
        assert!((dist(&m, 0.0, 0.0) - 0.0).abs() < 1e-9); // centre spot
        assert!(dist(&m, 20.0, 10.0) > 5.0);
        // The penalty arc exists only outside the penalty area.
        assert!(dist(&m, -41.5 + 9.15, 0.0) < 1e-9);
        assert!(dist(&m, -41.5 - 9.15, 0.0) > 1.0);
    }

    #[test]
    fn undistortion_inverts_distortion() {
        let k = [-0.05, 0.01, 0.0, 0.0, 0.0, 0.0];
        for (x, y) in [(0.3, -0.2), (0.0, 0.0), (-0.5, 0.28)] {
            let r2: f64 = x * x + y * y;
            let f = 1.0 + k[0] * r2 + k[1] * r2 * r2;
            let (ux, uy) = undistort_radial(x * f, y * f, &k);
            assert!((ux - x).abs() < 1e-10 && (uy - y).abs() < 1e-10);
        }
    }
}
