//! Human figures, the ball and the goals, drawn in true perspective from a 3-D stick model.
//!
//! An athlete is a set of 3-D joints (hips, knees, ankles, toes, shoulders, elbows, hands,
//! neck, head) posed by a running cycle whose amplitude grows with speed; limbs are capsules,
//! the torso the convex hull of its projected box, all shaded and drawn far side first. The
//! number is printed on the back (and small on the front) with an embedded font, squeezed by
//! the angle at which the camera sees it.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

use super::raster::{Patch, PixelBox};
use super::scene::{AgentPose, AgentSpec, BallPose, Rgb};
use crate::fonts::{self, NumberFont};
use crate::geom::{Camera, ImagePoint, WorldPoint};

/// A parsed font and the share of its pixel scale that a digit's height takes.
pub struct Face {
    pub font: FontRef<'static>,
    pub digit_height_of_scale: f32,
    pub name: &'static str,
}

impl Face {
    fn of(f: &NumberFont) -> Option<Face> {
        let font = f.font()?;
        // DejaVu Sans Bold keeps the factor the renderer has always used (digits are 0.729 em,
        // the scale spans ascent - descent = 1.164 em), so its clips stay byte for byte.
        let digit_height_of_scale = if f.name == fonts::default_number_font().name {
            0.626
        } else {
            fonts::digit_height_of_scale(&font)
        };
        Some(Face {
            font,
            digit_height_of_scale,
            name: f.name,
        })
    }
}

/// The embedded fonts: DejaVu Sans Bold for overlays, and every number font.
pub struct Fonts {
    pub bold: Face,
    numbers: Vec<Face>,
}

impl Fonts {
    pub fn new() -> Fonts {
        Fonts {
            bold: Face::of(fonts::default_number_font()).expect("the embedded DejaVu font parses"),
            numbers: fonts::number_fonts().filter_map(Face::of).collect(),
        }
    }

    /// The face of number font `f` (DejaVu Sans Bold for a font that does not parse, which a
    /// unit test of [`crate::fonts`] rules out).
    pub fn number(&self, f: &NumberFont) -> &Face {
        self.numbers
            .iter()
            .find(|face| face.name == f.name)
            .unwrap_or(&self.bold)
    }
}

impl Default for Fonts {
    fn default() -> Self {
        Self::new()
    }
}

/// How printed text looks: its colour and opacity, and an optional outline drawn around the
/// glyphs (colour, width in digit heights).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    pub colour: Rgb,
    pub alpha: f32,
    pub outline: Option<(Rgb, f64)>,
}

/// Draws `text` centred at (cx, cy) with digits `height_px` tall, squeezed horizontally by
/// `squeeze` in (0, 1].
#[allow(clippy::too_many_arguments)]
pub fn draw_text(
    patch: &mut Patch,
    face: &Face,
    text: &str,
    cx: f64,
    cy: f64,
    height_px: f64,
    squeeze: f64,
    style: TextStyle,
) {
    let font = &face.font;
    let sy = (height_px as f32 / face.digit_height_of_scale).max(1.0);
    let scale = PxScale {
        x: sy * squeeze as f32,
        y: sy,
    };
    let scaled = font.as_scaled(scale);
    let width: f32 = text
        .chars()
        .map(|c| scaled.h_advance(font.glyph_id(c)))
        .sum();
    let mut x = cx as f32 - width / 2.0;
    let baseline = cy as f32 + height_px as f32 / 2.0;
    let outline_px = style
        .outline
        .map(|(c, w)| (c, (w * height_px).round().max(1.0) as i64));
    let mut outlined_glyphs = Vec::new();
    for ch in text.chars() {
        let id = font.glyph_id(ch);
        let glyph = id.with_scale_and_position(scale, point(x, baseline));
        x += scaled.h_advance(id);
        let Some(outlined) = font.outline_glyph(glyph) else {
            continue;
        };
        let b = outlined.px_bounds();
        let (gx0, gy0) = (b.min.x as i64, b.min.y as i64);
        let Some((oc, r)) = outline_px else {
            outlined.draw(|gx, gy, c| {
                patch.paint(
                    gx0 + gx as i64,
                    gy0 + gy as i64,
                    style.colour,
                    c * style.alpha,
                );
            });
            continue;
        };
        // Outlined: the coverage, kept until every glyph's ring is drawn.
        let (w, h) = (b.width() as i64 + 1, b.height() as i64 + 1);
        let mut cov = vec![0.0f32; (w * h) as usize];
        outlined.draw(|gx, gy, c| {
            let (gx, gy) = (gx as i64, gy as i64);
            if gx < w && gy < h {
                cov[(gy * w + gx) as usize] = c.min(1.0);
            }
        });
        outlined_glyphs.push((oc, r, gx0, gy0, w, h, cov));
    }
    // The rings of all glyphs (each coverage dilated by a disc of radius r in the outline
    // colour) under all glyphs: a ring never covers a neighbouring digit.
    for (oc, r, gx0, gy0, w, h, cov) in &outlined_glyphs {
        let (oc, r, gx0, gy0, w, h) = (*oc, *r, *gx0, *gy0, *w, *h);
        let (dw, dh) = (w + 2 * r, h + 2 * r);
        let mut dil = vec![0.0f32; (dw * dh) as usize];
        for y in 0..h {
            for x in 0..w {
                let c = cov[(y * w + x) as usize];
                if c <= 0.0 {
                    continue;
                }
                for dy in -r..=r {
                    for dx in -r..=r {
                        if dx * dx + dy * dy > r * r {
                            continue;
                        }
                        let i = ((y + r + dy) * dw + x + r + dx) as usize;
                        dil[i] = dil[i].max(c);
                    }
                }
            }
        }
        for y in 0..dh {
            for x in 0..dw {
                let c = dil[(y * dw + x) as usize];
                patch.paint(gx0 - r + x, gy0 - r + y, oc, c * style.alpha);
            }
        }
    }
    for (_, _, gx0, gy0, w, h, cov) in &outlined_glyphs {
        for y in 0..*h {
            for x in 0..*w {
                let c = cov[(y * w + x) as usize];
                patch.paint(gx0 + x, gy0 + y, style.colour, c * style.alpha);
            }
        }
    }
}

/// One rendered athlete.
pub struct Figure {
    pub patch: Patch,
    /// Tight box of the body (alpha > 0.5), before motion blur: (x0, y0, x1, y1) pixels.
    pub body_box: PixelBox,
    /// Camera depth of the hips, metres (for drawing order).
    pub depth_m: f64,
    /// Height of the back number in pixels (0 when the back is not seen).
    pub back_number_px: f64,
    /// cos of the angle between the athlete's back and the camera (1 = back straight on).
    pub back_facing: f64,
}

/// Width of the outline of an outlined back number, in digit heights.
const NUMBER_OUTLINE_OF_DIGIT: f64 = 0.07;

fn shade(c: Rgb, k: f32) -> Rgb {
    [c[0] * k, c[1] * k, c[2] * k]
}

/// Renders one athlete; `None` when behind the camera or entirely outside the image.
pub fn render_athlete(
    cam: &Camera,
    spec: &AgentSpec,
    pose: &AgentPose,
    fonts: &Fonts,
    width: usize,
    height: usize,
    blur_exposure_s: f64,
) -> Option<Figure> {
    let h = spec.height_m;
    let (fx, fy) = (pose.facing_rad.cos(), pose.facing_rad.sin());
    let (lx, ly) = (-fy, fx);
    let speed = pose.speed_mps();
    let amp = 0.55 * (speed / 7.0).min(1.0);
    let s = pose.phase_rad.sin();
    let lean = 0.12 * (speed / 9.0).min(1.0);
    // Local (forward, left, up) -> world.
    let at = |fwd: f64, left: f64, up: f64| {
        WorldPoint::new(
            pose.x_m + fwd * fx + left * lx,
            pose.y_m + fwd * fy + left * ly,
            -up,
        )
    };
    let hip_h = 0.53 * h;
    let thigh = 0.245 * h;
    let shin = 0.246 * h;
    let mut joints: Vec<(&str, WorldPoint)> = Vec::new();
    for (side, swing) in [(1.0, amp * s), (-1.0, -amp * s)] {
        let knee_bend = 0.25
            + (amp * 1.6)
                * (0.5
                    - 0.5
                        * (pose.phase_rad
                            + if side > 0.0 {
                                0.0
                            } else {
                                std::f64::consts::PI
                            })
                        .cos());
        let hx = 0.0;
        let hl = side * 0.085 * h;
        let (kf, ku) = (hx + thigh * swing.sin(), hip_h - thigh * swing.cos());
        let a2 = swing - knee_bend;
        let (af, au) = (kf + shin * a2.sin(), (ku - shin * a2.cos()).max(0.035 * h));
        joints.push((
            if side > 0.0 { "hip_l" } else { "hip_r" },
            at(0.0, hl, hip_h),
        ));
        joints.push((if side > 0.0 { "knee_l" } else { "knee_r" }, at(kf, hl, ku)));
        joints.push((
            if side > 0.0 { "ankle_l" } else { "ankle_r" },
            at(af, hl, au),
        ));
        joints.push((
            if side > 0.0 { "toe_l" } else { "toe_r" },
            at(af + 0.11 * h, hl, (au - 0.03 * h).max(0.0)),
        ));
    }
    let sh_h = 0.815 * h;
    let sh_f = lean * sh_h * 0.4;
    for (side, swing) in [(1.0, -amp * s * 0.9), (-1.0, amp * s * 0.9)] {
        let sl = side * 0.13 * h;
        let upper = 0.17 * h;
        let fore = 0.15 * h;
        let (ef, eu) = (sh_f + upper * swing.sin(), sh_h - upper * swing.cos());
        let bend = 0.3 + 1.0 * (speed / 7.0).min(1.0);
        let a2 = swing + bend;
        let (hf, hu) = (ef + fore * a2.sin(), eu - fore * a2.cos());
        joints.push((if side > 0.0 { "sh_l" } else { "sh_r" }, at(sh_f, sl, sh_h)));
        joints.push((
            if side > 0.0 { "el_l" } else { "el_r" },
            at(ef, sl * 1.1, eu),
        ));
        joints.push((
            if side > 0.0 { "hand_l" } else { "hand_r" },
            at(hf, sl * 1.05, hu),
        ));
    }
    joints.push(("neck", at(sh_f * 1.1, 0.0, 0.87 * h)));
    joints.push(("head", at(sh_f * 1.2, 0.0, 0.925 * h)));
    joints.push(("feet", at(0.0, 0.0, 0.0)));

    // Depth and scale from the hips.
    let rot = cam.rotation();
    let cpos = nalgebra::Vector3::from(cam.position_meters);
    let hip_w = nalgebra::Vector3::new(pose.x_m, pose.y_m, -hip_h);
    let depth = (rot * (hip_w - cpos)).z;
    if depth <= 1.0 {
        return None;
    }
    let px_per_m = cam.x_focal_length / depth;
    let mut img: Vec<(&str, ImagePoint)> = Vec::with_capacity(joints.len());
    // Past the lens polynomial's fold a joint would be drawn back into the image, far from
    // where the lens shows it: such a figure is outside the view.
    for (name, w) in &joints {
        img.push((name, cam.project_in_view(*w)?));
    }
    let get = |n: &str| {
        img.iter()
            .find(|(k, _)| *k == n)
            .map(|(_, p)| (p.x_px, p.y_px))
            .expect("joint")
    };
    let (minx, maxx) = img
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, (_, p)| {
            (a.0.min(p.x_px), a.1.max(p.x_px))
        });
    let (miny, maxy) = img
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, (_, p)| {
            (a.0.min(p.y_px), a.1.max(p.y_px))
        });
    let margin = 0.2 * h * px_per_m + 3.0;
    // Motion during the exposure, in pixels.
    let moved = cam.project(WorldPoint::new(
        pose.x_m + pose.vx_mps * blur_exposure_s,
        pose.y_m + pose.vy_mps * blur_exposure_s,
        -hip_h,
    ))?;
    let here = cam.project(WorldPoint::new(pose.x_m, pose.y_m, -hip_h))?;
    let (bdx, bdy) = (moved.x_px - here.x_px, moved.y_px - here.y_px);
    let pad = margin + bdx.abs().max(bdy.abs());
    let (x0, y0, x1, y1) = (
        (minx - pad).floor() as i64,
        (miny - pad).floor() as i64,
        (maxx + pad).ceil() as i64,
        (maxy + pad).ceil() as i64,
    );
    if x1 < 0 || y1 < 0 || x0 >= width as i64 || y0 >= height as i64 || (x1 - x0) > 4 * width as i64
    {
        return None;
    }
    let mut patch = Patch::new(x0, y0, x1, y1);
    let r = |m: f64| (m * h * px_per_m).max(0.6);

    // Shadow on the grass under the feet.
    let shadow: Vec<(f64, f64)> = (0..12)
        .filter_map(|k| {
            let a = k as f64 / 12.0 * std::f64::consts::TAU;
            cam.project(WorldPoint::new(
                pose.x_m + 0.45 * a.cos() + 0.25,
                pose.y_m + 0.3 * a.sin() - 0.1,
                0.0,
            ))
            .map(|p| (p.x_px, p.y_px))
        })
        .collect();
    patch.polygon(&shadow, [0.02, 0.05, 0.02], 0.28);

    let kit = spec.kit;
    let boots: Rgb = [0.08, 0.08, 0.08];
    let camera_side = |n: &str| -> f64 {
        let w = joints
            .iter()
            .find(|(k, _)| *k == n)
            .map(|(_, w)| *w)
            .expect("joint");
        (rot * (nalgebra::Vector3::new(w.x_m, w.y_m, w.z_m) - cpos)).z
    };
    let legs_far_first = if camera_side("hip_l") > camera_side("hip_r") {
        ["l", "r"]
    } else {
        ["r", "l"]
    };
    let leg = |patch: &mut Patch, side: &str, dim: f32| {
        let (hip, knee, ankle, toe) = (
            get(&format!("hip_{side}")),
            get(&format!("knee_{side}")),
            get(&format!("ankle_{side}")),
            get(&format!("toe_{side}")),
        );
        let mid = (
            hip.0 + (knee.0 - hip.0) * 0.45,
            hip.1 + (knee.1 - hip.1) * 0.45,
        );
        patch.capsule(
            mid,
            knee,
            r(0.05),
            r(0.04),
            shade(spec.skin, dim),
            0.35,
            1.0,
        );
        patch.capsule(
            hip,
            mid,
            r(0.062),
            r(0.055),
            shade(kit.shorts, dim),
            0.35,
            1.0,
        );
        patch.capsule(
            knee,
            ankle,
            r(0.038),
            r(0.03),
            shade(kit.socks, dim),
            0.35,
            1.0,
        );
        patch.capsule(ankle, toe, r(0.03), r(0.025), boots, 0.2, 1.0);
    };
    let arm = |patch: &mut Patch, side: &str, dim: f32| {
        let (sh, el, hand) = (
            get(&format!("sh_{side}")),
            get(&format!("el_{side}")),
            get(&format!("hand_{side}")),
        );
        let short_sleeve = (sh.0 + (el.0 - sh.0) * 0.6, sh.1 + (el.1 - sh.1) * 0.6);
        patch.capsule(
            short_sleeve,
            el,
            r(0.03),
            r(0.027),
            shade(spec.skin, dim),
            0.3,
            1.0,
        );
        patch.capsule(
            el,
            hand,
            r(0.027),
            r(0.024),
            shade(spec.skin, dim),
            0.3,
            1.0,
        );
        let sleeve = kit.shirt;
        patch.capsule(
            sh,
            short_sleeve,
            r(0.042),
            r(0.034),
            shade(sleeve, dim),
            0.3,
            1.0,
        );
    };
    let arms_far_first = if camera_side("sh_l") > camera_side("sh_r") {
        ["l", "r"]
    } else {
        ["r", "l"]
    };
    leg(&mut patch, legs_far_first[0], 0.85);
    arm(&mut patch, arms_far_first[0], 0.85);
    leg(&mut patch, legs_far_first[1], 1.0);
    // Torso: hull of the projected shoulder and hip boxes.
    let mut torso_pts = Vec::new();
    for (fwd, up, half) in [(0.0, hip_h - 0.03 * h, 0.1 * h), (sh_f, sh_h, 0.14 * h)] {
        for (df, dl) in [
            (-0.07 * h, -half),
            (-0.07 * h, half),
            (0.07 * h, -half),
            (0.07 * h, half),
        ] {
            torso_pts.push(cam.project(at(fwd + df, dl, up))?);
        }
    }
    let hull = convex_hull(
        &torso_pts
            .iter()
            .map(|p| (p.x_px, p.y_px))
            .collect::<Vec<_>>(),
    );
    patch.polygon(&hull, shade(kit.shirt, 0.95), 1.0);
    // Shorts band at the hips.
    let mut shorts_pts = Vec::new();
    for up in [hip_h + 0.02 * h, hip_h - 0.08 * h] {
        for (df, dl) in [
            (-0.07 * h, -0.1 * h),
            (-0.07 * h, 0.1 * h),
            (0.07 * h, -0.1 * h),
            (0.07 * h, 0.1 * h),
        ] {
            shorts_pts.push(cam.project(at(0.0 + df, dl, up))?);
        }
    }
    let shorts_hull = convex_hull(
        &shorts_pts
            .iter()
            .map(|p| (p.x_px, p.y_px))
            .collect::<Vec<_>>(),
    );
    patch.polygon(&shorts_hull, kit.shorts, 1.0);
    // Number: on the back when the camera sees it, small on the chest otherwise.
    let view = {
        let (vx, vy) = (
            pose.x_m - cam.position_meters[0],
            pose.y_m - cam.position_meters[1],
        );
        let n = (vx * vx + vy * vy).sqrt().max(1e-9);
        (vx / n, vy / n)
    };
    let back_facing = fx * view.0 + fy * view.1;
    let mut back_number_px = 0.0;
    if let Some(n) = spec.jersey {
        let centre = cam.project(at(
            sh_f * 0.6 - 0.08 * h * back_facing.signum(),
            0.0,
            0.5 * (hip_h + sh_h),
        ))?;
        if back_facing > 0.15 {
            back_number_px = 0.16 * h * px_per_m;
            let alpha = (back_facing as f32 * 2.0).min(1.0);
            draw_text(
                &mut patch,
                fonts.number(kit.number_font),
                &n.to_string(),
                centre.x_px,
                centre.y_px,
                back_number_px,
                back_facing,
                TextStyle {
                    colour: kit.number,
                    alpha,
                    outline: kit.number_outline.map(|c| (c, NUMBER_OUTLINE_OF_DIGIT)),
                },
            );
        } else if back_facing < -0.3 {
            let chest = cam.project(at(0.08 * h, 0.05 * h, sh_h - 0.08 * h))?;
            draw_text(
                &mut patch,
                fonts.number(kit.number_font),
                &n.to_string(),
                chest.x_px,
                chest.y_px,
                0.05 * h * px_per_m,
                -back_facing,
                TextStyle {
                    colour: kit.number,
                    alpha: 0.9,
                    outline: None,
                },
            );
        }
    }
    arm(&mut patch, arms_far_first[1], 1.0);
    // Neck and head with hair.
    let (neck, head) = (get("neck"), get("head"));
    patch.capsule(
        neck,
        neck,
        r(0.03),
        r(0.03),
        shade(spec.skin, 0.85),
        0.2,
        1.0,
    );
    patch.capsule(head, head, r(0.062), r(0.062), spec.skin, 0.35, 1.0);
    let top = (head.0, head.1 - r(0.025));
    patch.capsule(top, top, r(0.05), r(0.05), spec.hair, 0.2, 1.0);

    let body_box = patch.extent(0.5)?;
    if blur_exposure_s > 0.0 {
        patch.motion_blur(bdx, bdy);
    }
    Some(Figure {
        patch,
        body_box,
        depth_m: depth,
        back_number_px,
        back_facing,
    })
}

/// Convex hull (monotone chain), counter-clockwise.
fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Ball radius, metres.
pub const BALL_RADIUS_M: f64 = 0.11;

/// Renders the ball (and its shadow when in the air); returns the patch, its box and depth.
pub fn render_ball(cam: &Camera, ball: &BallPose) -> Option<(Patch, PixelBox, f64)> {
    let centre = WorldPoint::new(ball.x_m, ball.y_m, ball.z_m - BALL_RADIUS_M);
    let c = cam.project(centre)?;
    let rot = cam.rotation();
    let depth = (rot
        * (nalgebra::Vector3::new(centre.x_m, centre.y_m, centre.z_m)
            - nalgebra::Vector3::from(cam.position_meters)))
    .z;
    if depth <= 1.0 {
        return None;
    }
    let rad = (BALL_RADIUS_M * cam.x_focal_length / depth).max(0.7);
    let shadow = cam.project(WorldPoint::new(ball.x_m + 0.1, ball.y_m, 0.0))?;
    let pad = rad + 4.0;
    let x0 = (c.x_px.min(shadow.x_px) - pad).floor() as i64;
    let y0 = (c.y_px.min(shadow.y_px) - pad).floor() as i64;
    let x1 = (c.x_px.max(shadow.x_px) + pad).ceil() as i64;
    let y1 = (c.y_px.max(shadow.y_px) + pad).ceil() as i64;
    let mut p = Patch::new(x0, y0, x1, y1);
    p.capsule(
        (shadow.x_px, shadow.y_px),
        (shadow.x_px + rad * 0.6, shadow.y_px),
        rad * 0.5,
        rad * 0.5,
        [0.02, 0.05, 0.02],
        0.0,
        0.0,
    );
    p.fade(0.35);
    p.capsule(
        (c.x_px, c.y_px),
        (c.x_px, c.y_px),
        rad,
        rad,
        [0.95, 0.95, 0.93],
        0.4,
        1.0,
    );
    let bx = (
        (c.x_px - rad).floor() as i64,
        (c.y_px - rad).floor() as i64,
        (c.x_px + rad).ceil() as i64,
        (c.y_px + rad).ceil() as i64,
    );
    Some((p, bx, depth))
}

/// Renders one goal (posts, crossbar and net); `side` is -1 for the left goal, +1 for the right.
pub fn render_goal(cam: &Camera, side: f64, width: usize, height: usize) -> Option<(Patch, f64)> {
    let gx = side * 52.5;
    let depth_m = 2.0;
    let post_y = 3.66;
    let bar_z = -2.44;
    let corners = [
        WorldPoint::new(gx, -post_y, 0.0),
        WorldPoint::new(gx, post_y, 0.0),
        WorldPoint::new(gx, -post_y, bar_z),
        WorldPoint::new(gx, post_y, bar_z),
        WorldPoint::new(gx + side * depth_m, -post_y, 0.0),
        WorldPoint::new(gx + side * depth_m, post_y, 0.0),
        WorldPoint::new(gx + side * depth_m, -post_y, bar_z),
        WorldPoint::new(gx + side * depth_m, post_y, bar_z),
    ];
    let proj: Vec<ImagePoint> = corners
        .iter()
        .map(|c| cam.project_in_view(*c))
        .collect::<Option<_>>()?;
    let (minx, maxx) = proj
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.x_px), a.1.max(p.x_px))
        });
    let (miny, maxy) = proj
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.y_px), a.1.max(p.y_px))
        });
    if maxx < -10.0 || maxy < -10.0 || minx > width as f64 + 10.0 || miny > height as f64 + 10.0 {
        return None;
    }
    let x0 = (minx.max(-10.0) - 6.0).floor() as i64;
    let x1 = (maxx.min(width as f64 + 10.0) + 6.0).ceil() as i64;
    let y0 = (miny.max(-10.0) - 6.0).floor() as i64;
    let y1 = (maxy.min(height as f64 + 10.0) + 6.0).ceil() as i64;
    let mut p = Patch::new(x0, y0, x1, y1);
    let rot = cam.rotation();
    let cpos = nalgebra::Vector3::from(cam.position_meters);
    let depth = (rot * (nalgebra::Vector3::new(gx, 0.0, -1.2) - cpos)).z;
    if depth <= 1.0 {
        return None;
    }
    let scale = cam.x_focal_length / depth;
    // Net: a grid on the back, the sides and the roof, thin and translucent.
    let net_r = (0.012 * scale).max(0.35);
    let white: Rgb = [0.9, 0.9, 0.9];
    let net_line = |a: WorldPoint, b: WorldPoint, p: &mut Patch| {
        if let (Some(pa), Some(pb)) = (cam.project_in_view(a), cam.project_in_view(b)) {
            p.capsule(
                (pa.x_px, pa.y_px),
                (pb.x_px, pb.y_px),
                net_r,
                net_r,
                white,
                0.0,
                0.0,
            );
        }
    };
    let step = 0.25;
    let net = &mut p;
    let back = gx + side * depth_m;
    let mut y = -post_y;
    while y <= post_y + 1e-9 {
        net_line(
            WorldPoint::new(back, y, 0.0),
            WorldPoint::new(back, y, bar_z),
            net,
        );
        net_line(
            WorldPoint::new(gx, y, bar_z),
            WorldPoint::new(back, y, bar_z),
            net,
        );
        y += step;
    }
    let mut z = 0.0;
    while z >= bar_z - 1e-9 {
        net_line(
            WorldPoint::new(back, -post_y, z),
            WorldPoint::new(back, post_y, z),
            net,
        );
        for sy in [-post_y, post_y] {
            net_line(
                WorldPoint::new(gx, sy, z),
                WorldPoint::new(back, sy, z),
                net,
            );
        }
        z -= step;
    }
    let mut x = 0.0;
    while x <= depth_m + 1e-9 {
        for sy in [-post_y, post_y] {
            net_line(
                WorldPoint::new(gx + side * x, sy, 0.0),
                WorldPoint::new(gx + side * x, sy, bar_z),
                net,
            );
        }
        net_line(
            WorldPoint::new(gx + side * x, -post_y, bar_z),
            WorldPoint::new(gx + side * x, post_y, bar_z),
            net,
        );
        x += step;
    }
    // The net is translucent; the posts drawn next are not.
    net.fade(0.45);
    // Posts and crossbar: 12 cm white tubes.
    let post_r = (0.06 * scale).max(0.6);
    for (a, b) in [
        (corners[0], corners[2]),
        (corners[1], corners[3]),
        (corners[2], corners[3]),
    ] {
        let (pa, pb) = (cam.project_in_view(a)?, cam.project_in_view(b)?);
        p.capsule(
            (pa.x_px, pa.y_px),
            (pb.x_px, pb.y_px),
            post_r,
            post_r,
            [0.97, 0.97, 0.97],
            0.3,
            1.0,
        );
    }
    Some((p, depth))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let h = convex_hull(&[(0.0, 0.0), (1.0, 0.0), (0.5, 0.5), (1.0, 1.0), (0.0, 1.0)]);
        assert_eq!(h.len(), 4);
    }

    #[test]
    fn digits_render_with_the_requested_height() {
        let fonts = Fonts::new();
        let mut p = Patch::new(0, 0, 100, 100);
        draw_text(
            &mut p,
            &fonts.bold,
            "7",
            50.0,
            50.0,
            30.0,
            1.0,
            TextStyle {
                colour: [1.0, 1.0, 1.0],
                alpha: 1.0,
                outline: None,
            },
        );
        let (_, y0, _, y1) = p.extent(0.5).unwrap();
        assert!(
            ((y1 - y0) as f64 - 30.0).abs() <= 3.0,
            "digit height {}",
            y1 - y0
        );
    }

    #[test]
    fn outlined_digits_are_ringed_by_the_outline_colour_and_every_number_font_draws() {
        let fonts = Fonts::new();
        let style = |outline| TextStyle {
            colour: [1.0, 1.0, 1.0],
            alpha: 1.0,
            outline,
        };
        let eight = |outline| {
            let mut p = Patch::new(0, 0, 100, 100);
            draw_text(
                &mut p,
                &fonts.bold,
                "8",
                50.0,
                50.0,
                30.0,
                1.0,
                style(outline),
            );
            p
        };
        let plain = eight(None);
        let ringed = eight(Some(([1.0, 0.0, 0.0], 0.1)));
        let count = |p: &Patch, f: &dyn Fn(&[f32; 4]) -> bool| p.px.iter().filter(|q| f(q)).count();
        let white = |q: &[f32; 4]| q[3] > 0.9 && q[1] > 0.9;
        let red = |q: &[f32; 4]| q[3] > 0.9 && q[0] > 0.9 && q[1] < 0.1;
        // The glyph itself is drawn as before, and a ring of outline (3 px here) surrounds it.
        assert!(count(&ringed, &white) as f64 > 0.9 * count(&plain, &white) as f64);
        assert!(count(&ringed, &red) > count(&plain, &white) / 2);
        let (a, b) = (plain.extent(0.5).unwrap(), ringed.extent(0.5).unwrap());
        assert!(b.0 <= a.0 - 2 && b.2 >= a.2 + 2, "{a:?} vs {b:?}");
        for f in crate::fonts::number_fonts() {
            let mut p = Patch::new(0, 0, 100, 100);
            draw_text(
                &mut p,
                fonts.number(f),
                "47",
                50.0,
                50.0,
                30.0,
                1.0,
                style(None),
            );
            let (_, y0, _, y1) = p.extent(0.5).unwrap();
            assert!(
                ((y1 - y0) as f64 - 30.0).abs() <= 4.0,
                "{}: {}",
                f.name,
                y1 - y0
            );
        }
    }
}
