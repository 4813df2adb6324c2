//! The broadcast camera over a clip: a fixed position in the main stand, pan and tilt that
//! follow the play with a smooth lag, a zoom that drifts between wide and tight shots, and now
//! and then a fast re-framing.

use super::scene::{Scene, SceneParams};
use crate::geom::{look_at_angles, Camera};
use crate::rng::Rng;

/// Focal length in pixels for a horizontal field of view.
pub fn focal_for_fov(width_px: u32, fov_deg: f64) -> f64 {
    width_px as f64 / 2.0 / (fov_deg.to_radians() / 2.0).tan()
}

/// One camera per frame.
pub fn camera_path(
    r: &mut Rng,
    params: &SceneParams,
    scene: &Scene,
    width_px: u32,
    height_px: u32,
    fps: f64,
) -> Vec<Camera> {
    let position = [
        r.range(-3.0, 3.0),
        r.range(50.0, 65.0),
        -r.range(12.0, 22.0),
    ];
    let k1 = if params.max_k1 > 0.0 {
        -r.range(0.0, params.max_k1)
    } else {
        0.0
    };
    let roll_deg = r.range(-0.6, 0.6);
    let aim_beyond_m = r.range(4.0, 10.0);
    let dt = 1.0 / fps;
    let fov_hi = params.fov_wide_deg.1;
    let log_fov = |r: &mut Rng| {
        if r.chance(params.tight_shot_p) {
            let (lo, hi) = params.fov_tight_deg;
            r.range(lo.ln(), hi.ln()).exp()
        } else {
            r.range(params.fov_wide_deg.0, params.fov_wide_deg.1)
        }
    };
    let first = scene.focus.first().copied().unwrap_or((0.0, 0.0));
    let mut aim = first;
    let mut fov = log_fov(r);
    let mut fov_target = fov;
    let mut next_zoom_s = r.range(3.0, 8.0);
    let mut fast_left_s = 0.0f64;
    let mut fast_offset = (0.0, 0.0);
    let mut t = 0.0;
    let mut out = Vec::with_capacity(scene.focus.len());
    for &(fx, fy) in &scene.focus {
        t += dt;
        if t >= next_zoom_s {
            fov_target = log_fov(r);
            next_zoom_s = t + r.range(3.0, 8.0);
        }
        if fast_left_s <= 0.0 && r.chance(params.fast_pan_per_s * dt) {
            fast_left_s = r.range(0.6, 1.5);
            fast_offset = (r.range(-25.0, 25.0), r.range(-8.0, 8.0));
            fov_target = (fov_target * 1.5).min(fov_hi);
        }
        let (goal_x, goal_y, tau) = if fast_left_s > 0.0 {
            fast_left_s -= dt;
            (fx + fast_offset.0, fy + fast_offset.1, 0.25)
        } else {
            // Frame the play with the ball in the lower half: aim a little beyond it, towards
            // the far side and the pitch centre, as broadcast directors do.
            (fx * 0.92, fy * 0.8 - aim_beyond_m, 0.9)
        };
        let k = 1.0 - (-dt / tau).exp();
        aim.0 += (goal_x - aim.0) * k;
        aim.1 += (goal_y - aim.1) * k;
        fov += (fov_target - fov) * (1.0 - (-dt / 1.5f64).exp());
        let (pan, tilt) = look_at_angles(position, [aim.0, aim.1]);
        let mut cam = Camera::with_angles(
            pan,
            tilt,
            roll_deg,
            focal_for_fov(width_px, fov),
            [width_px as f64 / 2.0, height_px as f64 / 2.0],
            position,
        );
        cam.radial_distortion[0] = k1;
        out.push(cam);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::WorldPoint;

    #[test]
    fn look_at_centres_the_target() {
        let pos = [1.0, 58.0, -16.0];
        for (x, y) in [(0.0, 0.0), (-40.0, 10.0), (30.0, -25.0)] {
            let (pan, tilt) = look_at_angles(pos, [x, y]);
            let cam = Camera::with_angles(pan, tilt, 0.0, 1500.0, [960.0, 540.0], pos);
            let p = cam.project(WorldPoint::new(x, y, 0.0)).unwrap();
            assert!(
                (p.x_px - 960.0).abs() < 1e-6 && (p.y_px - 540.0).abs() < 1e-6,
                "{p:?}"
            );
        }
        assert!((focal_for_fov(1920, 90.0) - 960.0).abs() < 1e-9);
    }
}
