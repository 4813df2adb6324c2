//! The simulated match: presets, kits, and the motion of the ball, players, goalkeepers,
//! referees and staff over the frames of a clip.
//!
//! Team shapes follow the ball (a 4-4-2 block that shifts and compresses towards it), the
//! nearest players chase the ball, goalkeepers stay near their goal, the referee keeps a few
//! metres from play, the two assistants walk their touchlines level with the last defender.
//! Speeds are capped at `max_speed_mps` and accelerations at `max_accel_mps2`.

use crate::fonts::{self, NumberFont};
use crate::rng::Rng;
use crate::state::{Role, Team};

/// Difficulty preset of a synthetic clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    Easy,
    Broadcast,
    Hard,
    /// Built to measure like the real broadcast frames of `../shared/realdata` (`gsr realism`,
    /// `scripts/realism_gap.sh`): wider views (smaller athletes, thinner lines), softer
    /// optics (which make JPEG blocks stand out as in real frames), more grass contrast,
    /// referees apart from the teams, keepers now and then in a shade of a team's shirt.
    Real,
}

impl std::str::FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "easy" => Ok(Preset::Easy),
            "broadcast" => Ok(Preset::Broadcast),
            "hard" => Ok(Preset::Hard),
            "real" => Ok(Preset::Real),
            _ => Err(format!(
                "unknown preset {s:?} (expected easy, broadcast, hard or real)"
            )),
        }
    }
}

/// What happens in a clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SceneKind {
    /// Open play: passes over the whole pitch, players in a 4-4-2 block following the ball.
    #[default]
    Open,
    /// A corner kick: the ball at a corner flag for 2-4 s, then crossed into the penalty area;
    /// 8 attackers in the goal area and penalty area, each closely marked by a defender
    /// (within a metre), the goalkeeper on the goal line; the camera frames the goalmouth.
    Corner,
}

impl std::str::FromStr for SceneKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "open" => Ok(SceneKind::Open),
            "corner" => Ok(SceneKind::Corner),
            _ => Err(format!("unknown scene {s:?} (expected open or corner)")),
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
    /// Range of the grass hue, degrees, drawn per clip; (72, 92) but for `real` (84, 100).
    pub grass_hue_deg: (f64, f64),
    /// Range of the grass value (HSV, 0-1), drawn per clip; (0.40, 0.58) but for `real`
    /// (0.46, 0.62).
    pub grass_value: (f64, f64),
    /// Range of the markings' opacity over the grass, drawn per clip; (0.70, 0.90) but for
    /// `real` (0.85, 1.0).
    pub line_alpha: (f64, f64),
    /// Range of the markings' white (0-1), drawn per clip; (0.80, 0.93) but for `real`
    /// (0.88, 0.98).
    pub line_white: (f64, f64),
    /// Probability that a stadium shadow crosses the pitch, and its darkening range.
    pub shadow_p: f64,
    pub shadow_strength: (f64, f64),
    /// Probability that the two outfield kits are a hard pair (close hues, or white vs light grey).
    pub hard_kits_p: f64,
    /// The referees' shirt is kept apart from both teams' shirts, as the laws of the game
    /// require (hard: on; easy and broadcast: off, so that their clips and the figures
    /// measured on them stay as they were: one broadcast clip in twenty dresses its referees
    /// in a team's black).
    pub referee_apart_from_teams: bool,
    /// Probability of staff ("other") near the touchline.
    pub staff_p: f64,
    /// Probability, per goalkeeper, of a kit in a shade of a team's shirt; 0 but for `real`
    /// (0.3).
    pub keeper_near_team_p: f64,
    /// Fraction of the players pulled into the penalty box at a set piece moment (both teams
    /// mixed there, the defending one goal-side).
    pub crowding: f64,
    /// JPEG quality range.
    pub jpeg_quality: (u8, u8),
    /// Sensor noise standard deviation range, in 8-bit levels.
    pub noise_sigma: (f64, f64),
    /// Strength of the per-clip colour cast (0 = none).
    pub colour_cast: f64,
    /// Motion blur on (exposure 1/50 s).
    pub motion_blur: bool,
    /// Range of the weight of the 4-neighbour mean in the camera pass (optics blur), drawn
    /// per clip; (0.1, 0.35) but for `real` (0.3, 0.6).
    pub optics_blur: (f64, f64),
    /// Extra passes of a separable [1 2 1] / 4 blur before the camera pass (soft lenses,
    /// upscaled or re-encoded broadcast); 0 but for `real` (1).
    pub soft_focus_passes: u32,
    /// Fastest athlete speed, m/s.
    pub max_speed_mps: f64,
    /// Largest acceleration, m/s^2.
    pub max_accel_mps2: f64,
    /// Typeface of the shirt numbers.
    /// Default (every preset): DejaVu Sans Bold, a template font.
    pub number_font: &'static NumberFont,
    /// Two-colour numbers: an outline of an accent colour around each digit.
    /// Default (every preset): `false`.
    pub outlined_numbers: bool,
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
                grass_hue_deg: (72.0, 92.0),
                grass_value: (0.40, 0.58),
                line_alpha: (0.70, 0.90),
                line_white: (0.80, 0.93),
                shadow_p: 0.0,
                shadow_strength: (0.0, 0.0),
                hard_kits_p: 0.0,
                referee_apart_from_teams: false,
                staff_p: 0.0,
                keeper_near_team_p: 0.0,
                crowding: 0.0,
                jpeg_quality: (90, 95),
                noise_sigma: (0.5, 1.0),
                colour_cast: 0.0,
                motion_blur: false,
                optics_blur: (0.1, 0.35),
                soft_focus_passes: 0,
                max_speed_mps: 7.0,
                max_accel_mps2: 3.0,
                number_font: fonts::default_number_font(),
                outlined_numbers: false,
            },
            Preset::Broadcast => SceneParams {
                fov_wide_deg: (28.0, 60.0),
                fov_tight_deg: (10.0, 28.0),
                tight_shot_p: 0.2,
                fast_pan_per_s: 0.04,
                max_k1: 0.03,
                stripe_contrast: (0.06, 0.16),
                grass_hue_deg: (72.0, 92.0),
                grass_value: (0.40, 0.58),
                line_alpha: (0.70, 0.90),
                line_white: (0.80, 0.93),
                shadow_p: 0.4,
                shadow_strength: (0.15, 0.35),
                hard_kits_p: 0.25,
                referee_apart_from_teams: false,
                staff_p: 0.5,
                keeper_near_team_p: 0.0,
                crowding: 0.0,
                jpeg_quality: (70, 95),
                noise_sigma: (1.0, 3.0),
                colour_cast: 0.04,
                motion_blur: true,
                optics_blur: (0.1, 0.35),
                soft_focus_passes: 0,
                max_speed_mps: 9.5,
                max_accel_mps2: 4.0,
                number_font: fonts::default_number_font(),
                outlined_numbers: false,
            },
            Preset::Hard => SceneParams {
                fov_wide_deg: (28.0, 60.0),
                fov_tight_deg: (8.0, 28.0),
                tight_shot_p: 0.35,
                fast_pan_per_s: 0.12,
                max_k1: 0.05,
                stripe_contrast: (0.08, 0.18),
                grass_hue_deg: (72.0, 92.0),
                grass_value: (0.40, 0.58),
                line_alpha: (0.70, 0.90),
                line_white: (0.80, 0.93),
                shadow_p: 0.9,
                shadow_strength: (0.3, 0.5),
                hard_kits_p: 0.8,
                referee_apart_from_teams: true,
                staff_p: 0.8,
                keeper_near_team_p: 0.0,
                crowding: 0.6,
                jpeg_quality: (70, 85),
                noise_sigma: (2.0, 4.0),
                colour_cast: 0.08,
                motion_blur: true,
                optics_blur: (0.1, 0.35),
                soft_focus_passes: 0,
                max_speed_mps: 9.5,
                max_accel_mps2: 4.5,
                number_font: fonts::default_number_font(),
                outlined_numbers: false,
            },
            // Set against `gsr realism` on ../shared/realdata (see the README's realism
            // table): wide main-camera views where athletes are about 55 px tall at 1080
            // rows, few tight shots, lines 4-6 px, edges rising over 2-2.5 px, JPEG blocks as
            // visible as in real frames, stronger stripes and stadium shadows; kits and
            // crowding between broadcast and hard, keepers now and then near a team's shirt.
            Preset::Real => SceneParams {
                fov_wide_deg: (38.0, 70.0),
                fov_tight_deg: (16.0, 38.0),
                tight_shot_p: 0.05,
                fast_pan_per_s: 0.06,
                max_k1: 0.03,
                stripe_contrast: (0.1, 0.22),
                grass_hue_deg: (84.0, 100.0),
                grass_value: (0.46, 0.62),
                line_alpha: (0.85, 1.0),
                line_white: (0.88, 0.98),
                shadow_p: 0.6,
                shadow_strength: (0.2, 0.45),
                hard_kits_p: 0.35,
                referee_apart_from_teams: true,
                staff_p: 0.8,
                keeper_near_team_p: 0.3,
                crowding: 0.4,
                jpeg_quality: (82, 95),
                noise_sigma: (1.5, 3.5),
                colour_cast: 0.06,
                motion_blur: true,
                optics_blur: (0.3, 0.6),
                soft_focus_passes: 1,
                max_speed_mps: 9.5,
                max_accel_mps2: 4.5,
                number_font: fonts::default_number_font(),
                outlined_numbers: false,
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
    /// Typeface of the printed numbers.
    pub number_font: &'static NumberFont,
    /// Colour of the numbers' outline, for two-colour (outlined) numbers.
    pub number_outline: Option<Rgb>,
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

/// Euclidean distance of two colours in sRGB (0..1 per channel).
fn rgb_distance(a: &Rgb, b: &Rgb) -> f32 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>().sqrt()
}

/// The referees' shirt is at least this far from both teams' shirts in sRGB (0..1): close
/// kits stay (dark navy beside dark grey, 0.25; orange beside orange-red, 0.21; black beside
/// dark grey, 0.42), the same kit does not (black beside black, or dark navy beside black,
/// 0.18).
const MIN_REFEREE_SHIRT_DISTANCE: f32 = 0.2;

/// Hard pairs: indices into PALETTE with close colours.
const HARD_PAIRS: [(usize, usize); 5] = [(0, 1), (2, 3), (4, 5), (5, 6), (9, 13)];

/// Luma of a colour (0.3 R + 0.59 G + 0.11 B).
fn luma(c: Rgb) -> f32 {
    0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2]
}

fn contrast_number(shirt: Rgb) -> Rgb {
    let luma = luma(shirt);
    if luma > 0.55 {
        rgb(25, 25, 30)
    } else {
        rgb(245, 245, 245)
    }
}

/// A shade of `shirt` 0.1-0.35 away in sRGB: a fifth darker for a light shirt, a fifth of
/// the way to white for a dark one (a keeper's kit beside a team's).
fn shade_of(shirt: Rgb) -> Rgb {
    let luma = luma(shirt);
    if luma > 0.4 {
        shirt.map(|c| c * 0.8)
    } else {
        shirt.map(|c| c + (1.0 - c) * 0.2)
    }
}

/// The outline of an outlined number: an accent unlike both the shirt and the number (gold
/// around a light number, red around a dark one).
fn outline_of(number: Rgb) -> Rgb {
    if number[0] + number[1] + number[2] > 1.5 {
        rgb(225, 180, 30)
    } else {
        rgb(200, 30, 40)
    }
}

/// The number typeface and outline of the kits of `params`.
fn number_look(params: &SceneParams, number: Rgb) -> (&'static NumberFont, Option<Rgb>) {
    (
        params.number_font,
        params.outlined_numbers.then(|| outline_of(number)),
    )
}

fn kit_of(shirt_idx: usize, r: &mut Rng, params: &SceneParams) -> Kit {
    let (a, b, c) = PALETTE[shirt_idx];
    let shirt = rgb(a, b, c);
    let shorts = if r.chance(0.5) {
        shirt
    } else {
        let (a, b, c) = PALETTE[*r.pick(&[0usize, 9, 4, 13])];
        rgb(a, b, c)
    };
    let socks = if r.chance(0.6) { shirt } else { shorts };
    let number = contrast_number(shirt);
    let (number_font, number_outline) = number_look(params, number);
    Kit {
        shirt,
        shorts,
        socks,
        number,
        number_font,
        number_outline,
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
                let shirt = |i: usize| rgb(PALETTE[i].0, PALETTE[i].1, PALETTE[i].2);
                if rgb_distance(&shirt(a), &shirt(b)) > 0.35 {
                    break (a, b);
                }
            }
        };
        let teams = [kit_of(i, r, params), kit_of(j, r, params)];
        // Goalkeepers: bright colours unlike either team.
        let gk_choices = [
            rgb(40, 220, 60),
            rgb(250, 230, 40),
            rgb(255, 110, 10),
            rgb(30, 200, 220),
            rgb(240, 60, 200),
        ];
        let mut g0 = *r.pick(&gk_choices);
        let mut g1 = *r.pick(&gk_choices);
        while g1 == g0 {
            g1 = *r.pick(&gk_choices);
        }
        // Now and then a keeper in a shade of a team's shirt (a dark green keeper beside a
        // green team): drawn only where the preset asks for it, so other clips keep their draws.
        if params.keeper_near_team_p > 0.0 {
            for g in [&mut g0, &mut g1] {
                if r.chance(params.keeper_near_team_p) {
                    let t = teams[r.below(2)].shirt;
                    *g = shade_of(t);
                }
            }
        }
        let gk = |shirt: Rgb| {
            let number = contrast_number(shirt);
            let (number_font, number_outline) = number_look(params, number);
            Kit {
                shirt,
                shorts: rgb(25, 25, 30),
                socks: shirt,
                number,
                number_font,
                number_outline,
            }
        };
        // The referees wear a shirt unlike both teams' (the laws of the game): a draw too
        // close to a team's shirt takes the first option that is not (no further draw, so
        // the clips of every other match stay as they were).
        let referee_choices = [
            rgb(20, 20, 24),
            rgb(230, 200, 20),
            rgb(240, 80, 40),
            rgb(40, 40, 60),
        ];
        let apart = |c: &Rgb| {
            teams
                .iter()
                .all(|t| rgb_distance(c, &t.shirt) >= MIN_REFEREE_SHIRT_DISTANCE)
        };
        let drawn = *r.pick(&referee_choices);
        let referee_shirt = if !params.referee_apart_from_teams || apart(&drawn) {
            drawn
        } else {
            referee_choices.iter().copied().find(apart).unwrap_or(drawn)
        };
        Kits {
            teams,
            goalkeepers: [gk(g0), gk(g1)],
            referee: Kit {
                shirt: referee_shirt,
                shorts: rgb(20, 20, 24),
                socks: rgb(20, 20, 24),
                number: contrast_number(referee_shirt),
                number_font: params.number_font,
                number_outline: None,
            },
            staff: Kit {
                shirt: rgb(60, 60, 70),
                shorts: rgb(40, 40, 50),
                socks: rgb(30, 30, 30),
                number: rgb(200, 200, 200),
                number_font: params.number_font,
                number_outline: None,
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
    /// Where the camera operator looks, per frame (pitch metres): the ball in open play, the
    /// goalmouth with the ball at a corner.
    pub focus: Vec<(f64, f64)>,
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

/// A fixed pseudo-random value in [lo, hi) for agent index `i` (positions that do not move).
fn r_slot(i: usize, lo: f64, hi: f64) -> f64 {
    let k = ((i as u64 + 1).wrapping_mul(2654435761) % 1000) as f64 / 1000.0;
    lo + (hi - lo) * k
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
        let focus = all_ball.iter().map(|b| (b.x_m, b.y_m)).collect();
        Scene {
            agents,
            poses: all_poses,
            ball: all_ball,
            focus,
            kits,
        }
    }

    /// Simulates a clip of the given kind ([`Scene::simulate`] for open play).
    pub fn simulate_kind(
        r: &mut Rng,
        params: &SceneParams,
        frames: u32,
        fps: f64,
        kind: SceneKind,
    ) -> Scene {
        let open = Self::simulate(r, params, frames, fps);
        match kind {
            SceneKind::Open => open,
            SceneKind::Corner => Self::corner(r, params, open, frames, fps),
        }
    }

    /// A corner kick for team 0 (attacking +x) on the agents, kits and staff of `base`.
    fn corner(r: &mut Rng, params: &SceneParams, base: Scene, frames: u32, fps: f64) -> Scene {
        let agents = base.agents;
        let dt = 1.0 / fps;
        let side = if r.chance(0.5) { 1.0 } else { -1.0 };
        let flag = (52.0, side * 33.6);
        let wait_s = r.range(2.0, 4.0);
        let cross_s = r.range(0.9, 1.4);
        let landing = (r.range(45.0, 50.0), r.range(-6.0, 6.0));
        let attackers: Vec<usize> = (0..agents.len())
            .filter(|&i| agents[i].team_index == Some(0) && agents[i].role == Role::Player)
            .collect();
        let defenders: Vec<usize> = (0..agents.len())
            .filter(|&i| agents[i].team_index == Some(1) && agents[i].role == Role::Player)
            .collect();
        // The taker, 8 attackers in the box, one back; 8 markers, one on the near post, one up.
        let taker = attackers[attackers.len() - 1];
        let in_box: Vec<usize> = attackers[1..9].to_vec();
        let markers: Vec<usize> = defenders[..8].to_vec();
        let spot = |r: &mut Rng| (r.range(41.0, 51.5), r.range(-10.0, 10.0));
        let mut targets: Vec<(f64, f64)> = in_box.iter().map(|_| spot(r)).collect();
        let mut retarget_s: Vec<f64> = in_box.iter().map(|_| r.range(0.5, 2.0)).collect();
        let near_post = (51.5, side * 3.2);
        let mut poses: Vec<AgentPose> = agents
            .iter()
            .map(|_| AgentPose {
                x_m: 0.0,
                y_m: 0.0,
                vx_mps: 0.0,
                vy_mps: 0.0,
                facing_rad: r.range(-3.1, 3.1),
                phase_rad: r.range(0.0, std::f64::consts::TAU),
            })
            .collect();
        // Where everybody else stands.
        let rest = |i: usize, a: &AgentSpec, ball: (f64, f64), t: f64| -> (f64, f64) {
            match (a.role, a.team_index) {
                (Role::Goalkeeper, Some(1)) => (52.0, (ball.1 * 0.08).clamp(-2.5, 2.5)),
                (Role::Goalkeeper, _) => (-46.0, 0.0),
                (Role::Player, Some(0)) => (r_slot(i, 2.0, 8.0), r_slot(i + 5, -15.0, 15.0)),
                (Role::Player, _) => (r_slot(i, 28.0, 34.0), r_slot(i + 3, -12.0, 12.0)),
                (Role::Referee, _) => match a.track_id % 3 {
                    0 => (35.0, -side * 10.0),
                    1 => (38.0, -34.8),
                    _ => (38.0, 34.8),
                },
                _ => (a.slot.0 + 3.0 * (t * 0.2).sin(), a.slot.1),
            }
        };
        for (i, a) in agents.iter().enumerate() {
            let (x, y) = if let Some(k) = in_box.iter().position(|&j| j == i) {
                targets[k]
            } else if i == taker {
                (flag.0 + 1.0, flag.1 + side * 0.8)
            } else {
                rest(i, a, flag, 0.0)
            };
            poses[i].x_m = x + r.range(-0.5, 0.5);
            poses[i].y_m = y + r.range(-0.5, 0.5);
        }
        for (k, &m) in markers.iter().enumerate() {
            let a = poses[in_box[k]];
            poses[m].x_m = a.x_m + 0.7;
            poses[m].y_m = a.y_m + r.range(-0.4, 0.4);
        }
        let mut all_poses = Vec::with_capacity(frames as usize);
        let mut all_ball = Vec::with_capacity(frames as usize);
        let mut focus = Vec::with_capacity(frames as usize);
        let mut ball: BallPose;
        let mut loose_target = landing;
        let mut loose_from = landing;
        let mut loose_t = 0.0;
        let mut loose_len = 0.0;
        for f in 0..frames {
            let t = f as f64 * dt;
            // The ball: still at the flag, crossed, then loose in the box.
            if t < wait_s {
                ball = BallPose {
                    x_m: flag.0,
                    y_m: flag.1,
                    z_m: 0.0,
                };
            } else if t < wait_s + cross_s {
                let u = (t - wait_s) / cross_s;
                ball = BallPose {
                    x_m: flag.0 + (landing.0 - flag.0) * u,
                    y_m: flag.1 + (landing.1 - flag.1) * u,
                    z_m: -6.0 * 4.0 * u * (1.0 - u),
                };
            } else {
                loose_t += dt;
                if loose_t >= loose_len {
                    loose_from = loose_target;
                    loose_target = (r.range(38.0, 51.0), r.range(-14.0, 14.0));
                    let d = ((loose_target.0 - loose_from.0).powi(2)
                        + (loose_target.1 - loose_from.1).powi(2))
                    .sqrt();
                    loose_len = d / r.range(6.0, 14.0) + r.range(0.2, 1.0);
                    loose_t = 0.0;
                }
                let u = (loose_t / loose_len).min(1.0);
                ball = BallPose {
                    x_m: loose_from.0 + (loose_target.0 - loose_from.0) * u,
                    y_m: loose_from.1 + (loose_target.1 - loose_from.1) * u,
                    z_m: 0.0,
                };
            }
            let live = t >= wait_s;
            // Jostling before the kick, a rush to the ball after it.
            let box_speed = if live { params.max_speed_mps } else { 3.5 };
            for k in 0..in_box.len() {
                retarget_s[k] -= dt;
                if retarget_s[k] <= 0.0 {
                    targets[k] = if live && k % 3 == 0 {
                        (ball.x_m, ball.y_m)
                    } else {
                        let (x, y) = targets[k];
                        (
                            (x + r.range(-3.0, 3.0)).clamp(40.0, 51.8),
                            (y + r.range(-3.0, 3.0)).clamp(-12.0, 12.0),
                        )
                    };
                    retarget_s[k] = r.range(0.5, 2.0);
                }
            }
            let ball_xy = (ball.x_m, ball.y_m);
            let prev = poses.clone();
            for (i, a) in agents.iter().enumerate() {
                let (tx, ty, speed) = if let Some(k) = in_box.iter().position(|&j| j == i) {
                    (targets[k].0, targets[k].1, box_speed)
                } else if let Some(k) = markers.iter().position(|&j| j == i) {
                    // Goal side of the attacker, within a metre.
                    let p = prev[in_box[k]];
                    (p.x_m + 0.7, p.y_m + 0.2, params.max_speed_mps)
                } else if i == taker {
                    if live {
                        (47.0, side * 12.0, params.max_speed_mps)
                    } else {
                        (flag.0 + 1.0, flag.1 + side * 0.8, 2.0)
                    }
                } else if a.role == Role::Player && a.team_index == Some(1) && i == defenders[8] {
                    (near_post.0, near_post.1, 4.0)
                } else {
                    let (x, y) = rest(i, a, ball_xy, t);
                    (x, y, 5.0)
                };
                steer(
                    &mut poses[i],
                    tx,
                    ty,
                    speed * (a.height_m / 1.95).sqrt(),
                    params.max_accel_mps2,
                    dt,
                    Some(ball_xy),
                );
            }
            all_poses.push(poses.clone());
            all_ball.push(ball);
            // The director frames the goalmouth with the taker in view before the kick.
            let w = if live { 0.45 } else { 0.3 };
            focus.push((
                47.0 * (1.0 - w) + ball.x_m * w,
                side * 6.0 * (1.0 - w) + ball.y_m * w,
            ));
        }
        Scene {
            agents,
            poses: all_poses,
            ball: all_ball,
            focus,
            kits: base.kits,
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
                // Set piece: players crowd the box the ball is near, both teams mixed, as at
                // a corner: the defending team with more of its players (1.5 times the share,
                // at most 0.9: nearly all of them) and goal-side of the attackers, as
                // defenders mark (defenders 4.5-9.9 m from the goal line, attackers 7.5-12.9
                // m); the attackers keep the rest back.
                if crowd > 0.0 {
                    let goal_x: f64 = if ball.x_m >= 0.0 { 52.5 } else { -52.5 };
                    let k = ((a.track_id * 2654435761) % 100) as f64 / 100.0;
                    let defends = (goal_x < 0.0) == (team == 0);
                    let share = if defends {
                        (1.5 * crowd).min(0.9)
                    } else {
                        crowd
                    };
                    if k < share {
                        let depth = if defends { 4.5 } else { 7.5 };
                        let bx = goal_x - goal_x.signum() * (depth + 5.4 * k / share);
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
    fn presets_parse_and_real_keeps_the_referees_apart_in_a_softer_image() {
        for (name, p) in [
            ("easy", Preset::Easy),
            ("broadcast", Preset::Broadcast),
            ("hard", Preset::Hard),
            ("real", Preset::Real),
        ] {
            assert_eq!(name.parse::<Preset>(), Ok(p));
        }
        assert!("reel".parse::<Preset>().unwrap_err().contains("real"));
        let real = SceneParams::preset(Preset::Real);
        let broadcast = SceneParams::preset(Preset::Broadcast);
        assert!(real.referee_apart_from_teams);
        assert!(real.soft_focus_passes > broadcast.soft_focus_passes);
        // Wider views than broadcast: the athletes stand smaller in the frame.
        assert!(real.fov_wide_deg.0 > broadcast.fov_wide_deg.0);
        assert!(real.tight_shot_p < broadcast.tight_shot_p);
        // Every other preset keeps the draws it had (its clips stay byte-identical).
        for p in [Preset::Easy, Preset::Broadcast, Preset::Hard] {
            let q = SceneParams::preset(p);
            assert_eq!(q.optics_blur, (0.1, 0.35));
            assert_eq!(q.soft_focus_passes, 0);
            assert_eq!(q.grass_hue_deg, (72.0, 92.0));
            assert_eq!(q.grass_value, (0.40, 0.58));
            assert_eq!(q.line_alpha, (0.70, 0.90));
            assert_eq!(q.line_white, (0.80, 0.93));
            assert_eq!(q.keeper_near_team_p, 0.0);
        }
        // Some real-preset keepers wear a shade of a team's shirt, close to it but not it.
        let near = (0..200)
            .map(|seed| Kits::draw(&mut Rng::new(seed), &real))
            .flat_map(|k| {
                k.goalkeepers
                    .map(|g| k.teams.map(|t| rgb_distance(&g.shirt, &t.shirt)))
            })
            .filter(|d| d.iter().any(|d| (0.05..0.4).contains(d)))
            .count();
        assert!(
            (40..=200).contains(&near),
            "{near} of 400 keepers near a team"
        );
    }

    #[test]
    fn the_referees_never_wear_a_teams_shirt() {
        let black = rgb(20, 20, 24);
        let mut teams_in_black = 0;
        for preset in [Preset::Easy, Preset::Broadcast, Preset::Hard, Preset::Real] {
            let p = SceneParams {
                referee_apart_from_teams: true,
                ..SceneParams::preset(preset)
            };
            for seed in 0..300 {
                let k = Kits::draw(&mut Rng::new(seed), &p);
                for t in &k.teams {
                    assert!(
                        rgb_distance(&k.referee.shirt, &t.shirt) >= MIN_REFEREE_SHIRT_DISTANCE,
                        "{preset:?} seed {seed}: referee {:?} beside team {:?}",
                        k.referee.shirt,
                        t.shirt
                    );
                    teams_in_black += usize::from(rgb_distance(&t.shirt, &black) < 0.01);
                }
            }
        }
        // Teams in the most frequent referees' colour occur, so the rule is exercised; without
        // it (broadcast as it was) some referees wear a team's shirt.
        assert!(teams_in_black > 20, "{teams_in_black}");
        let off = SceneParams::preset(Preset::Broadcast);
        let clashes = (0..300)
            .filter(|&seed| {
                let k = Kits::draw(&mut Rng::new(seed), &off);
                k.teams
                    .iter()
                    .any(|t| rgb_distance(&k.referee.shirt, &t.shirt) < MIN_REFEREE_SHIRT_DISTANCE)
            })
            .count();
        assert!(clashes > 0);
        // The rule draws nothing: with it on, the random stream goes on as with it off, and
        // a draw that does not clash is kept.
        let on = SceneParams {
            referee_apart_from_teams: true,
            ..off.clone()
        };
        for seed in 0..300 {
            let (mut r_off, mut r_on) = (Rng::new(seed), Rng::new(seed));
            let (k_off, k_on) = (Kits::draw(&mut r_off, &off), Kits::draw(&mut r_on, &on));
            assert_eq!(r_off.below(1 << 30), r_on.below(1 << 30), "seed {seed}");
            let clash = k_off
                .teams
                .iter()
                .any(|t| rgb_distance(&k_off.referee.shirt, &t.shirt) < MIN_REFEREE_SHIRT_DISTANCE);
            assert_eq!(clash, k_off != k_on, "seed {seed}");
        }
    }

    #[test]
    fn at_the_hard_set_piece_defenders_stand_goal_side_of_the_attackers() {
        let p = SceneParams::preset(Preset::Hard);
        let mut crowded = 0;
        for seed in 1..=5 {
            let a = Scene::simulate(&mut Rng::new(seed), &p, 300, 25.0);
            // Per goal and team, over the frames with at least 5 players of each team in that
            // penalty area: their mean distance from the goal line.
            for side in [-1.0f64, 1.0] {
                let mut depth = [(0.0, 0usize); 2];
                for poses in &a.poses {
                    let mut frame = [(0.0, 0usize); 2];
                    for (i, q) in poses.iter().enumerate() {
                        let ag = &a.agents[i];
                        let d = 52.5 - q.x_m * side;
                        if ag.role == Role::Player && d < 16.5 && q.y_m.abs() < 20.16 {
                            let t = ag.team_index.unwrap();
                            frame[t].0 += d;
                            frame[t].1 += 1;
                        }
                    }
                    if frame.iter().all(|f| f.1 >= 5) {
                        crowded += 1;
                        for t in 0..2 {
                            depth[t].0 += frame[t].0;
                            depth[t].1 += frame[t].1;
                        }
                    }
                }
                if depth.iter().all(|d| d.1 > 0) {
                    // Team 0 defends the left goal (x < 0).
                    let defender = usize::from(side > 0.0);
                    let mean = |t: usize| depth[t].0 / depth[t].1 as f64;
                    assert!(
                        mean(defender) + 1.0 < mean(1 - defender),
                        "seed {seed}: defenders {} m, attackers {} m from the goal line",
                        mean(defender),
                        mean(1 - defender)
                    );
                }
            }
        }
        // The crowd moment happens.
        assert!(crowded > 50, "{crowded} crowded frames");
    }

    #[test]
    fn a_corner_crowds_the_penalty_area_with_marked_attackers() {
        let p = SceneParams::preset(Preset::Broadcast);
        let a = Scene::simulate_kind(&mut Rng::new(7), &p, 150, 25.0, SceneKind::Corner);
        let b = Scene::simulate_kind(&mut Rng::new(7), &p, 150, 25.0, SceneKind::Corner);
        assert_eq!(a.poses, b.poses);
        assert_eq!(
            (a.poses.len(), a.focus.len(), a.ball.len()),
            (150, 150, 150)
        );
        // The ball starts at a corner flag.
        assert!(
            a.ball[0].x_m > 51.0 && a.ball[0].y_m.abs() > 33.0,
            "{:?}",
            a.ball[0]
        );
        for (f, poses) in a.poses.iter().enumerate().step_by(10) {
            let in_area: Vec<&AgentPose> = poses
                .iter()
                .filter(|q| q.x_m > 52.5 - 16.5 && q.y_m.abs() < 20.16)
                .collect();
            assert!(
                in_area.len() >= 14,
                "frame {f}: {} in the area",
                in_area.len()
            );
            // Before the kick every attacker in the area has a marker within 1.5 m.
            if f < 40 {
                for (i, q) in poses.iter().enumerate() {
                    let att = a.agents[i].team_index == Some(0)
                        && a.agents[i].role == Role::Player
                        && q.x_m > 40.0
                        && q.y_m.abs() < 12.0;
                    if !att {
                        continue;
                    }
                    let marked = poses.iter().enumerate().any(|(j, o)| {
                        a.agents[j].team_index == Some(1)
                            && ((o.x_m - q.x_m).powi(2) + (o.y_m - q.y_m).powi(2)).sqrt() < 1.5
                    });
                    assert!(marked, "frame {f}: attacker {i} unmarked");
                }
            }
        }
        // Speed limits hold as in open play.
        for f in 1..a.poses.len() {
            for (i, q) in a.poses[f].iter().enumerate() {
                let o = a.poses[f - 1][i];
                let d = ((q.x_m - o.x_m).powi(2) + (q.y_m - o.y_m).powi(2)).sqrt();
                assert!(d * 25.0 <= p.max_speed_mps + 1e-9, "agent {i} frame {f}");
            }
        }
        // The camera looks at the goalmouth, not at the flag.
        assert!(
            a.focus[0].1.abs() < 20.0 && a.focus[0].0 > 40.0,
            "{:?}",
            a.focus[0]
        );
        assert_eq!("corner".parse::<SceneKind>(), Ok(SceneKind::Corner));
        assert!("penalty".parse::<SceneKind>().is_err());
    }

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
