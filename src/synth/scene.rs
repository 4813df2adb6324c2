//! The simulated match: presets, kits, and the motion of the ball, players, goalkeepers,
//! referees and staff over the frames of a clip.
//!
//! Team shapes follow the ball (a 4-4-2 block that shifts and compresses towards it), the
//! nearest players chase the ball, goalkeepers stay near their goal, the referee keeps a few
//! metres from play, the two assistants walk their touchlines level with the last defender.
//! Speeds are capped at `max_speed_mps` and accelerations at `max_accel_mps2`.

use crate::rng::Rng;
use crate::state::{Role, Team};

/// Difficulty preset of a synthetic clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    Easy,
    Broadcast,
    Hard,
}

impl std::str::FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "easy" => Ok(Preset::Easy),
            "broadcast" => Ok(Preset::Broadcast),
            "hard" => Ok(Preset::Hard),
            _ => Err(format!(
                "unknown preset {s:?} (expected easy, broadcast or hard)"
            )),
        }
    }
}

/// Everything that makes a clip easy or hard, with the values of each preset.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneParams {
    /// Horizontal field of view of the usual wide shots, degrees (broadcast: 28 to 60), drawn
    /// uniformly.
    pub fov_wide_deg: (f64, f64),
    /// Field of view of tight shots, degrees (broadcast: 10 to 28), drawn log-uniformly.
    pub fov_tight_deg: (f64, f64),
    /// Share of zoom targets that are tight shots (broadcast: 0.2).
    pub tight_shot_p: f64,
    /// Probability per second of a fast re-framing (pan and zoom jump).
    pub fast_pan_per_s: f64,
    /// Largest |k1| of the radial distortion (0 = none).
    pub max_k1: f64,
    /// Mowing-stripe contrast range (relative brightness).
    pub stripe_contrast: (f64, f64),
    /// Probability that a stadium shadow crosses the pitch, and its darkening range.
    pub shadow_p: f64,
    pub shadow_strength: (f64, f64),
    /// Probability that the two outfield kits are a hard pair (close hues, or white vs light grey).
    pub hard_kits_p: f64,
    /// Probability of staff ("other") near the touchline.
    pub staff_p: f64,
    /// Fraction of the players pulled into the penalty box at a set piece moment.
    pub crowding: f64,
    /// JPEG quality range.
    pub jpeg_quality: (u8, u8),
    /// Sensor noise standard deviation range, in 8-bit levels.
    pub noise_sigma: (f64, f64),
    /// Strength of the per-clip colour cast (0 = none).
    pub colour_cast: f64,
    /// Motion blur on (exposure 1/50 s).
    pub motion_blur: bool,
    /// Fastest athlete speed, m/s.
    pub max_speed_mps: f64,
    /// Largest acceleration, m/s^2.
    pub max_accel_mps2: f64,
}

impl SceneParams {
    pub fn preset(p: Preset) -> Self {
        match p {
            Preset::Easy => SceneParams {
                fov_wide_deg: (30.0, 50.0),
                fov_tight_deg: (22.0, 30.0),
                tight_shot_p: 0.05,
                fast_pan_per_s: 0.0,
                max_k1: 0.0,
                stripe_contrast: (0.02, 0.05),
                shadow_p: 0.0,
                shadow_strength: (0.0, 0.0),
                hard_kits_p: 0.0,
                staff_p: 0.0,
                crowding: 0.0,
                jpeg_quality: (90, 95),
                noise_sigma: (0.5, 1.0),
                colour_cast: 0.0,
                motion_blur: false,
                max_speed_mps: 7.0,
                max_accel_mps2: 3.0,
            },
            Preset::Broadcast => SceneParams {
                fov_wide_deg: (28.0, 60.0),
                fov_tight_deg: (10.0, 28.0),
                tight_shot_p: 0.2,
                fast_pan_per_s: 0.04,
                max_k1: 0.03,
                stripe_contrast: (0.06, 0.16),
                shadow_p: 0.4,
                shadow_strength: (0.15, 0.35),
                hard_kits_p: 0.25,
                staff_p: 0.5,
                crowding: 0.0,
                jpeg_quality: (70, 95),
                noise_sigma: (1.0, 3.0),
                colour_cast: 0.04,
                motion_blur: true,
                max_speed_mps: 9.5,
                max_accel_mps2: 4.0,
            },
            Preset::Hard => SceneParams {
                fov_wide_deg: (28.0, 60.0),
                fov_tight_deg: (8.0, 28.0),
                tight_shot_p: 0.35,
                fast_pan_per_s: 0.12,
                max_k1: 0.05,
                stripe_contrast: (0.08, 0.18),
                shadow_p: 0.9,
                shadow_strength: (0.3, 0.5),
                hard_kits_p: 0.8,
                staff_p: 0.8,
                crowding: 0.6,
                jpeg_quality: (70, 85),
                noise_sigma: (2.0, 4.0),
                colour_cast: 0.08,
                motion_blur: true,
                max_speed_mps: 9.5,
                max_accel_mps2: 4.5,
            },
        }
    }
}

/// An RGB colour, components in [0, 1] (linear-ish display values).
pub type Rgb = [f32; 3];

/// Clothing colours of one athlete group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kit {
    pub shirt: Rgb,
    pub shorts: Rgb,
    pub socks: Rgb,
    /// Colour of the printed numbers.
    pub number: Rgb,
}

fn rgb(r: u8, g: u8, b: u8) -> Rgb {
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0]
}

/// Shirt colours teams wear. Pairs of close entries make hard kit pairs.
const PALETTE: [(u8, u8, u8); 14] = [
    (235, 235, 235), // white
    (190, 192, 196), // light grey
    (200, 20, 30),   // red
    (150, 20, 45),   // maroon
    (20, 40, 140),   // navy
    (40, 110, 210),  // royal blue
    (120, 180, 230), // sky blue
    (250, 200, 20),  // yellow
    (245, 130, 20),  // orange
    (20, 20, 24),    // black
    (110, 30, 120),  // purple
    (20, 120, 60),   // green
    (230, 90, 150),  // pink
    (80, 80, 90),    // dark grey
];

/// Hard pairs: indices into PALETTE with close colours.
const HARD_PAIRS: [(usize, usize); 5] = [(0, 1), (2, 3), (4, 5), (5, 6), (9, 13)];

fn contrast_number(shirt: Rgb) -> Rgb {
    let luma = 0.3 * shirt[0] + 0.59 * shirt[1] + 0.11 * shirt[2];
    if luma > 0.55 {
        rgb(25, 25, 30)
    } else {
        rgb(245, 245, 245)
    }
}

fn kit_of(shirt_idx: usize, r: &mut Rng) -> Kit {
    let (a, b, c) = PALETTE[shirt_idx];
    let shirt = rgb(a, b, c);
    let shorts = if r.chance(0.5) {
        shirt
    } else {
        let (a, b, c) = PALETTE[*r.pick(&[0usize, 9, 4, 13])];
        rgb(a, b, c)
    };
    let socks = if r.chance(0.6) { shirt } else { shorts };
    Kit {
        shirt,
        shorts,
        socks,
        number: contrast_number(shirt),
    }
}

/// Kits of a match: two outfield teams, two goalkeepers, the referees.
#[derive(Debug, Clone, PartialEq)]
pub struct Kits {
    pub teams: [Kit; 2],
    pub goalkeepers: [Kit; 2],
    pub referee: Kit,
    pub staff: Kit,
}

impl Kits {
    pub fn draw(r: &mut Rng, params: &SceneParams) -> Kits {
        let (i, j) = if r.chance(params.hard_kits_p) {
            let (a, b) = *r.pick(&HARD_PAIRS);
            if r.chance(0.5) {
                (a, b)
            } else {
                (b, a)
            }
        } else {
            // Two clearly different shirts: at least 0.35 apart in RGB.
            loop {
                let a = r.below(PALETTE.len());
                let b = r.below(PALETTE.len());
                let d: f32 = (0..3)
                    .map(|k| {
                        let ca = [PALETTE[a].0, PALETTE[a].1, PALETTE[a].2][k] as f32 / 255.0;
                        let cb = [PALETTE[b].0, PALETTE[b].1, PALETTE[b].2][k] as f32 / 255.0;
                        (ca - cb).powi(2)
                    })
                    .sum::<f32>()
                    .sqrt();
                if d > 0.35 {
                    break (a, b);
                }
            }
        };
        let teams = [kit_of(i, r), kit_of(j, r)];
        // Goalkeepers: bright colours unlike either team.
        let gk_choices = [
            rgb(40, 220, 60),
            rgb(250, 230, 40),
            rgb(255, 110, 10),
            rgb(30, 200, 220),
            rgb(240, 60, 200),
        ];
        let g0 = *r.pick(&gk_choices);
        let mut g1 = *r.pick(&gk_choices);
        while g1 == g0 {
            g1 = *r.pick(&gk_choices);
        }
        let gk = |shirt: Rgb| Kit {
            shirt,
            shorts: rgb(25, 25, 30),
            socks: shirt,
            number: contrast_number(shirt),
        };
        let referee_shirt = *r.pick(&[
            rgb(20, 20, 24),
            rgb(230, 200, 20),
            rgb(240, 80, 40),
            rgb(40, 40, 60),
        ]);
        Kits {
            teams,
            goalkeepers: [gk(g0), gk(g1)],
            referee: Kit {
                shirt: referee_shirt,
                shorts: rgb(20, 20, 24),
                socks: rgb(20, 20, 24),
                number: contrast_number(referee_shirt),
            },
            staff: Kit {
                shirt: rgb(60, 60, 70),
                shorts: rgb(40, 40, 50),
                socks: rgb(30, 30, 30),
                number: rgb(200, 200, 200),
            },
        }
    }
}

/// Who an agent is.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSpec {
    pub track_id: u64,
    pub role: Role,
    /// Index of the team (0 defends the left goal) for players and goalkeepers.
    pub team_index: Option<usize>,
    pub jersey: Option<u16>,
    pub kit: Kit,
    pub height_m: f64,
    pub skin: Rgb,
    pub hair: Rgb,
    /// Formation slot (players only), in the team's own frame (x towards the opponent goal).
    pub slot: (f64, f64),
}

impl AgentSpec {
    /// Team side as the dataset writes it.
    pub fn team(&self) -> Option<Team> {
        self.team_index
            .map(|i| if i == 0 { Team::Left } else { Team::Right })
    }
}

/// Where an agent is in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentPose {
    pub x_m: f64,
    pub y_m: f64,
    pub vx_mps: f64,
    pub vy_mps: f64,
    /// Facing direction, radians (0 along +x, counter-clockwise towards +y).
    pub facing_rad: f64,
    /// Running cycle phase, radians.
    pub phase_rad: f64,
}

impl AgentPose {
    pub fn speed_mps(&self) -> f64 {
        (self.vx_mps * self.vx_mps + self.vy_mps * self.vy_mps).sqrt()
    }
}

/// The ball in one frame (z negative above ground).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallPose {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

/// The simulated match: who is there and where everybody is in every frame.
#[derive(Debug, Clone)]
pub struct Scene {
    pub agents: Vec<AgentSpec>,
    /// `poses[frame][agent]`.
    pub poses: Vec<Vec<AgentPose>>,
    pub ball: Vec<BallPose>,
    pub kits: Kits,
}

/// 4-4-2 slots in a team's own frame: x from own goal line (metres towards the opponent),
/// y across. Index 0 is the goalkeeper.
const FORMATION: [(f64, f64); 11] = [
    (3.0, 0.0),
    (22.0, -22.0),
    (18.0, -8.0),
    (18.0, 8.0),
    (22.0, 22.0),
    (40.0, -24.0),
    (36.0, -8.0),
    (36.0, 8.0),
    (40.0, 24.0),
    (56.0, -6.0),
    (56.0, 6.0),
];

fn skin(r: &mut Rng) -> Rgb {
    let tones = [
        rgb(241, 194, 160),
        rgb(224, 172, 130),
        rgb(198, 134, 90),
        rgb(141, 85, 54),
        rgb(94, 58, 38),
    ];
    *r.pick(&tones)
}

fn hair(r: &mut Rng) -> Rgb {
    *r.pick(&[
        rgb(20, 15, 10),
        rgb(60, 40, 25),
        rgb(110, 80, 40),
        rgb(200, 170, 110),
        rgb(30, 30, 30),
    ])
}

/// Steers a pose towards a target with speed and acceleration limits, advancing the running
/// phase with the distance covered.
fn steer(
    p: &mut AgentPose,
    tx: f64,
    ty: f64,
    max_speed: f64,
    max_acc: f64,
    dt: f64,
    face: Option<(f64, f64)>,
) {
    let (dx, dy) = (tx - p.x_m, ty - p.y_m);
    let dist = (dx * dx + dy * dy).sqrt();
    // Desired speed: arrive smoothly (slow down within 4 m).
    let want = (dist * 1.2).min(max_speed);
    let (wx, wy) = if dist > 1e-6 {
        (dx / dist * want, dy / dist * want)
    } else {
        (0.0, 0.0)
    };
    let (ax, ay) = (wx - p.vx_mps, wy - p.vy_mps);
    let a = (ax * ax + ay * ay).sqrt();
    let scale = if a > max_acc * dt {
        max_acc * dt / a
    } else {
        1.0
    };
    p.vx_mps += ax * scale;
    p.vy_mps += ay * scale;
    let s = p.speed_mps();
    if s > max_speed {
        p.vx_mps *= max_speed / s;
        p.vy_mps *= max_speed / s;
    }
    p.x_m += p.vx_mps * dt;
    p.y_m += p.vy_mps * dt;
    let s = p.speed_mps();
    // Stride about 0.9 m per half cycle at running speed.
    p.phase_rad = (p.phase_rad + s * dt / 0.9 * std::f64::consts::PI) % std::f64::consts::TAU;
    let desired_facing = match face {
        Some((fx, fy)) if s < 2.0 => (fy - p.y_m).atan2(fx - p.x_m),
        _ if s > 0.3 => p.vy_mps.atan2(p.vx_mps),
        _ => p.facing_rad,
    };
    let mut d = desired_facing - p.facing_rad;
    while d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    }
    while d < -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    p.facing_rad += d.clamp(-6.0 * dt, 6.0 * dt);
}

impl Scene {
    /// Simulates `frames` frames at `fps`.
    pub fn simulate(r: &mut Rng, params: &SceneParams, frames: u32, fps: f64) -> Scene {
        let kits = Kits::draw(r, params);
        let mut agents = Vec::new();
        let mut next_id = 1u64;
        let mut numbers: Vec<u16> = (2..=40).collect();
        for team in 0..2 {
            r.shuffle(&mut numbers);
            for (k, slot) in FORMATION.iter().enumerate() {
                let gk = k == 0;
                agents.push(AgentSpec {
                    track_id: next_id,
                    role: if gk { Role::Goalkeeper } else { Role::Player },
                    team_index: Some(team),
                    jersey: Some(if gk { 1 } else { numbers[k] }),
                    kit: if gk {
                        kits.goalkeepers[team]
                    } else {
                        kits.teams[team]
                    },
                    height_m: r.range(1.70, 1.95),
                    skin: skin(r),
                    hair: hair(r),
                    slot: *slot,
                });
                next_id += 1;
            }
        }
        for _ in 0..3 {
            agents.push(AgentSpec {
                track_id: next_id,
                role: Role::Referee,
                team_index: None,
                jersey: None,
                kit: kits.referee,
                height_m: r.range(1.72, 1.90),
                skin: skin(r),
                hair: hair(r),
                slot: (0.0, 0.0),
            });
            next_id += 1;
        }
        let staff = r.chance(params.staff_p);
        if staff {
            agents.push(AgentSpec {
                track_id: next_id,
                role: Role::Other,
                team_index: None,
                jersey: None,
                kit: kits.staff,
                height_m: r.range(1.70, 1.90),
                skin: skin(r),
                hair: hair(r),
                slot: (r.range(-20.0, 20.0), 36.5),
            });
        }

        let dt = 1.0 / fps;
        // Ball: passes between random points, biased towards play; sometimes long switches.
        let mut ball = BallPose {
            x_m: r.range(-20.0, 20.0),
            y_m: r.range(-15.0, 15.0),
            z_m: 0.0,
        };
        let mut ball_target = (ball.x_m, ball.y_m);
        let mut pass_t = 0.0;
        let mut pass_len_s = 0.0;
        let mut hold_s = 0.0;
        let mut pass_from = (ball.x_m, ball.y_m);
        let mut poses: Vec<AgentPose> = agents
            .iter()
            .map(|a| {
                let (x, y) = Self::target_of(a, &ball, params.crowding, 0.0);
                AgentPose {
                    x_m: x + r.range(-2.0, 2.0),
                    y_m: y + r.range(-2.0, 2.0),
                    vx_mps: 0.0,
                    vy_mps: 0.0,
                    facing_rad: r.range(-3.1, 3.1),
                    phase_rad: r.range(0.0, std::f64::consts::TAU),
                }
            })
            .collect();
        let mut all_poses = Vec::with_capacity(frames as usize);
        let mut all_ball = Vec::with_capacity(frames as usize);
        // A set piece moment crowding the box, for the hard preset.
        let crowd_window = if params.crowding > 0.0 {
            let start = r.range(0.0, frames as f64 * dt * 0.6);
            Some((start, start + 8.0))
        } else {
            None
        };
        for f in 0..frames {
            let t = f as f64 * dt;
            // Ball flight.
            if pass_t < pass_len_s {
                pass_t += dt;
                let u = (pass_t / pass_len_s).min(1.0);
                ball.x_m = pass_from.0 + (ball_target.0 - pass_from.0) * u;
                ball.y_m = pass_from.1 + (ball_target.1 - pass_from.1) * u;
                // Lofted passes above 25 m.
                let len = ((ball_target.0 - pass_from.0).powi(2)
                    + (ball_target.1 - pass_from.1).powi(2))
                .sqrt();
                let apex = if len > 25.0 { -0.12 * len } else { 0.0 };
                ball.z_m = apex * 4.0 * u * (1.0 - u);
            } else if hold_s > 0.0 {
                hold_s -= dt;
                ball.z_m = 0.0;
            } else {
                // New pass: mostly short, sometimes a long switch of play.
                pass_from = (ball.x_m, ball.y_m);
                let long = r.chance(0.15);
                let len = if long {
                    r.range(25.0, 50.0)
                } else {
                    r.range(6.0, 22.0)
                };
                // Play spends much of its time in the final thirds: passes lean towards the
                // goal the ball is nearer to, and back out again from the goal line.
                let towards = if ball.x_m >= 0.0 {
                    0.0
                } else {
                    std::f64::consts::PI
                };
                let ang = if ball.x_m.abs() < 38.0 && r.chance(0.5) {
                    towards + r.range(-1.0, 1.0)
                } else {
                    r.range(0.0, std::f64::consts::TAU)
                };
                let tx = (ball.x_m + len * ang.cos()).clamp(-48.0, 48.0);
                let ty = (ball.y_m + len * ang.sin()).clamp(-30.0, 30.0);
                ball_target = (tx, ty);
                let ball_speed = if long {
                    r.range(18.0, 25.0)
                } else {
                    r.range(9.0, 16.0)
                };
                let d = ((tx - pass_from.0).powi(2) + (ty - pass_from.1).powi(2)).sqrt();
                pass_len_s = d / ball_speed;
                pass_t = 0.0;
                hold_s = r.range(0.3, 2.5);
            }
            let crowd = match crowd_window {
                Some((a, b)) if t >= a && t <= b => params.crowding,
                _ => 0.0,
            };
            // The two nearest outfield players of each team chase the ball.
            let mut chasers = Vec::new();
            for team in 0..2 {
                let mut d: Vec<(f64, usize)> = agents
                    .iter()
                    .enumerate()
                    .filter(|(_, a)| a.role == Role::Player && a.team_index == Some(team))
                    .map(|(i, _)| {
                        (
                            (poses[i].x_m - ball.x_m).powi(2) + (poses[i].y_m - ball.y_m).powi(2),
                            i,
                        )
                    })
                    .collect();
                d.sort_by(|a, b| a.0.total_cmp(&b.0));
                chasers.extend(d.iter().take(if team == 0 { 1 } else { 2 }).map(|x| x.1));
            }
            for (i, a) in agents.iter().enumerate() {
                let (mut tx, mut ty) = Self::target_of(a, &ball, crowd, t);
                let mut max_speed = params.max_speed_mps * (a.height_m / 1.95).sqrt();
                if chasers.contains(&i) {
                    tx = ball.x_m;
                    ty = ball.y_m;
                } else if a.role != Role::Player {
                    max_speed = max_speed.min(6.5);
                }
                steer(
                    &mut poses[i],
                    tx,
                    ty,
                    max_speed,
                    params.max_accel_mps2,
                    dt,
                    Some((ball.x_m, ball.y_m)),
                );
            }
            all_poses.push(poses.clone());
            all_ball.push(ball);
        }
        Scene {
            agents,
            poses: all_poses,
            ball: all_ball,
            kits,
        }
    }

    /// Where an agent wants to be given the ball (before chasing).
    fn target_of(a: &AgentSpec, ball: &BallPose, crowd: f64, t: f64) -> (f64, f64) {
        match a.role {
            Role::Player | Role::Goalkeeper => {
                let team = a.team_index.unwrap_or(0);
                // Team 0 attacks towards +x (defends the left goal).
                let dir = if team == 0 { 1.0 } else { -1.0 };
                let (sx, sy) = a.slot;
                if a.role == Role::Goalkeeper {
                    let gx =
                        -dir * 52.5 + dir * (sx + 0.05 * (ball.x_m * dir + 52.5).max(0.0) / 10.0);
                    return (gx, (ball.y_m * 0.15).clamp(-5.0, 5.0));
                }
                // Block position: slot shifted with the ball, compressed across the pitch.
                let base_x = -dir * 52.5 + dir * sx;
                let shift_x = ball.x_m * 0.55;
                let x = base_x * 0.7 + shift_x + dir * 4.0;
                let y = sy * 0.8 + ball.y_m * 0.35;
                // Set piece: many players crowd the box the ball is near.
                if crowd > 0.0 {
                    let goal_x: f64 = if ball.x_m >= 0.0 { 52.5 } else { -52.5 };
                    let k = ((a.track_id * 2654435761) % 100) as f64 / 100.0;
                    if k < crowd {
                        let bx = goal_x - goal_x.signum() * (6.0 + 9.0 * k);
                        let by = (k * 37.0 % 1.0 - 0.5) * 30.0;
                        return (bx, by);
                    }
                }
                (x.clamp(-51.0, 51.0), y.clamp(-32.0, 32.0))
            }
            Role::Referee => {
                // Main referee near play; assistants on the touchlines.
                match a.track_id % 3 {
                    0 => (ball.x_m - 8.0, ball.y_m + 8.0),
                    1 => ((ball.x_m * 0.8).clamp(0.0, 50.0), -34.8),
                    _ => ((ball.x_m * 0.8).clamp(-50.0, 0.0), 34.8),
                }
            }
            _ => (a.slot.0 + 3.0 * (t * 0.2).sin(), a.slot.1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_respects_speed_limits_and_is_deterministic() {
        let p = SceneParams::preset(Preset::Broadcast);
        let a = Scene::simulate(&mut Rng::new(4), &p, 250, 25.0);
        let b = Scene::simulate(&mut Rng::new(4), &p, 250, 25.0);
        assert_eq!(a.poses, b.poses);
        assert!(a.agents.len() >= 25);
        for f in 1..a.poses.len() {
            for (i, pose) in a.poses[f].iter().enumerate() {
                let prev = a.poses[f - 1][i];
                let d = ((pose.x_m - prev.x_m).powi(2) + (pose.y_m - prev.y_m).powi(2)).sqrt();
                assert!(
                    d * 25.0 <= p.max_speed_mps + 1e-9,
                    "agent {i} frame {f}: {} m/s",
                    d * 25.0
                );
                let dv = ((pose.vx_mps - prev.vx_mps).powi(2)
                    + (pose.vy_mps - prev.vy_mps).powi(2))
                .sqrt();
                assert!(
                    dv * 25.0 <= p.max_accel_mps2 + 1e-9,
                    "agent {i} frame {f}: {} m/s^2",
                    dv * 25.0
                );
            }
        }
        let roles: Vec<Role> = a.agents.iter().map(|x| x.role).collect();
        assert_eq!(roles.iter().filter(|r| **r == Role::Goalkeeper).count(), 2);
        assert_eq!(roles.iter().filter(|r| **r == Role::Player).count(), 20);
        assert_eq!(roles.iter().filter(|r| **r == Role::Referee).count(), 3);
    }
}
