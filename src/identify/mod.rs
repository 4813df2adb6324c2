//! Identification: team, role and jersey number of every tracklet of a clip.
//!
//! Per detection, [`colour::KitSampler`] takes the shirt and shorts colours and
//! [`jersey::read_number`] tries to read the back number. Per tracklet, the kit is the median
//! colour over its detections after the shadow gain ([`colour`]); [`team::cluster_teams`] splits
//! the kits into two teams and outliers; [`role::assign_outlier_roles`] names the outliers
//! (goalkeeper, referee, other) from where they spend the clip;
//! [`team::left_team_goal_side`] gives the team sides from who stands goal-side of whom;
//! [`jersey::vote_number`] turns the reads of a player tracklet into a number or null.
//! Goalkeepers take the side of the goal they stand in.

pub mod colour;
pub mod jersey;
pub mod role;
pub mod team;

use colour::{linear_to_lab, KitParams, KitSample};
use jersey::{JerseyParams, JerseyRead};
use role::{RoleParams, TrackletPlace};
use team::{KitDescriptor, TeamParams};

use crate::state::{Attributes, Role, Team};

/// A match has at most this many officials in view (referee, two assistants, fourth official):
/// a kit group of more tracklets is a team.
const MAX_OFFICIALS: usize = 4;

/// Settings of every identification step.
#[derive(Debug, Clone)]
pub struct IdentifyParams {
    pub kit: KitParams,
    pub team: TeamParams,
    pub role: RoleParams,
    pub jersey: JerseyParams,
    /// A box more than this share under the clip's broadcast graphics
    /// ([`crate::field::OverlayMask`]) gives no kit colour and no number.
    /// Default: `0.2`.
    pub max_overlay_share: f64,
}

impl Default for IdentifyParams {
    fn default() -> Self {
        IdentifyParams {
            kit: KitParams::default(),
            team: TeamParams::default(),
            role: RoleParams::default(),
            jersey: JerseyParams::default(),
            max_overlay_share: 0.2,
        }
    }
}

/// What one tracklet's detections showed.
#[derive(Debug, Clone, Default)]
pub struct TrackletEvidence {
    /// Kit colours of the detections where they could be taken.
    pub kits: Vec<KitSample>,
    /// Frame and pitch position (bottom middle, metres) of the detections placed on the pitch.
    pub places: Vec<(u32, [f64; 2])>,
    /// Frame and horizontal image centre of every detection (the side fallback of a clip
    /// without any pitch position).
    pub image_x: Vec<(u32, f64)>,
    /// Numbers read on the detections.
    pub reads: Vec<JerseyRead>,
    /// Detections of the tracklet (read or not).
    pub observations: usize,
}

fn median(mut v: Vec<f32>) -> f32 {
    v.sort_by(f32::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The median grass luminance beside the athletes of a clip: the shadow gain's reference.
pub fn reference_grass_luminance(tracklets: &[TrackletEvidence]) -> Option<f32> {
    let v: Vec<f32> = tracklets
        .iter()
        .flat_map(|t| t.kits.iter().filter_map(|k| k.grass_luminance))
        .filter(|y| *y > 0.0)
        .collect();
    (!v.is_empty()).then(|| median(v))
}

/// The kit descriptor of a tracklet: component medians in CIELAB of its samples after the
/// shadow gain (reference / local grass luminance, bounded to 0.4..2.5; no gain without a local
/// grass reading).
pub fn kit_descriptor(samples: &[KitSample], reference: Option<f32>) -> Option<KitDescriptor> {
    if samples.is_empty() {
        return None;
    }
    let gain = |k: &KitSample| match (reference, k.grass_luminance) {
        (Some(r), Some(g)) if g > 0.0 => (r / g).clamp(0.4, 2.5),
        _ => 1.0,
    };
    let labs: Vec<[f32; 3]> = samples
        .iter()
        .map(|k| linear_to_lab(k.shirt_linear.map(|c| c * gain(k))))
        .collect();
    let shorts: Vec<[f32; 3]> = samples
        .iter()
        .filter_map(|k| {
            k.shorts_linear
                .map(|s| linear_to_lab(s.map(|c| c * gain(k))))
        })
        .collect();
    let med = |v: &[[f32; 3]], k: usize| median(v.iter().map(|c| c[k]).collect());
    Some(KitDescriptor {
        shirt_lab: [med(&labs, 0), med(&labs, 1), med(&labs, 2)],
        shorts_lab: (shorts.len() * 3 >= samples.len() && !shorts.is_empty())
            .then(|| [med(&shorts, 0), med(&shorts, 1), med(&shorts, 2)]),
        samples: samples.len(),
    })
}

/// The role and team of each athlete of one still (`athletes[i]`: the kit sample, the place
/// and the image x of one detection, frame numbers ignored): the teams are split from the
/// frame's kits as for a clip ([`team::cluster_teams`]), the odd kits named by
/// [`role::assign_still_roles`], every player joins the nearer team kit, and the sides come from
/// who stands goal-side of whom (as in a clip: [`team::left_team_goal_side`]; image x without a
/// camera). Numbers are left to the caller (one read
/// each, no vote).
pub fn identify_still(athletes: &[TrackletEvidence], p: &IdentifyParams) -> Vec<Attributes> {
    let kits = kit_descriptors(athletes);
    let weights = vec![1.0; athletes.len()];
    let team_params = TeamParams {
        min_start_separation_delta_e: p.role.still.team_start_separation_delta_e,
        ..p.team.clone()
    };
    let clusters = team::cluster_teams(&kits, &weights, &team_params);
    let place = |t: &TrackletEvidence| t.places.first().map(|q| q.1);
    let places: Vec<Option<[f64; 2]>> = athletes.iter().map(place).collect();
    let nearer = |i: usize| {
        clusters.as_ref().and_then(|c| {
            let d = c.distances[i];
            (kits[i].is_some() && d[0].is_finite()).then(|| {
                if d[0] <= d[1] {
                    (0usize, d[0])
                } else {
                    (1, d[1])
                }
            })
        })
    };
    let odd: Vec<Option<f32>> = (0..athletes.len())
        .map(|i| nearer(i).map(|n| n.1))
        .collect();
    let roles = role::assign_still_roles(&odd, &places, &p.role);
    let team_index: Vec<Option<usize>> = (0..athletes.len())
        .map(|i| {
            (roles[i] == Role::Player)
                .then(|| nearer(i).map(|n| n.0))
                .flatten()
        })
        .collect();
    let keeper_x: Vec<Option<f64>> = places.iter().map(|q| q.map(|q| q[0])).collect();
    with_sides(athletes, &roles, &team_index, &keeper_x, &p.team)
}

/// The attributes of every tracklet of one clip (same order as `tracklets`). `roles`, when
/// given, fixes the role of each tracklet (a role oracle): teams and numbers are then found for
/// those roles, so the team and jersey steps are measured without role errors.
pub fn identify_tracklets(
    tracklets: &[TrackletEvidence],
    roles_given: Option<&[Role]>,
    p: &IdentifyParams,
) -> Vec<Attributes> {
    let kits = kit_descriptors(tracklets);
    let weights: Vec<f64> = tracklets.iter().map(|t| t.kits.len() as f64).collect();
    let places: Vec<Option<TrackletPlace>> = tracklets
        .iter()
        .map(|t| TrackletPlace::of(&t.places, &p.role))
        .collect();
    // Staff, photographers and ball boys stand beyond the lines: their kits must not compete
    // with the teams' (a steward seen in every frame outweighs a team half hidden in a crowd).
    // They are left out of the split and named as odd kits are (referee when they dress as
    // the referees, else other).
    let off_pitch: Vec<bool> = places
        .iter()
        .map(|pl| pl.is_some_and(|pl| pl.outside_share >= p.role.other_outside_share))
        .collect();
    let split = |left_out: &[bool]| {
        let team_kits: Vec<Option<KitDescriptor>> = kits
            .iter()
            .zip(left_out)
            .map(|(k, &out)| if out { None } else { *k })
            .collect();
        team::cluster_teams(&team_kits, &weights, &p.team).map(|mut c| {
            for (i, k) in kits.iter().enumerate() {
                if let (true, Some(k)) = (left_out[i], k) {
                    c.distances[i] = c
                        .centres
                        .map(|t| team::kit_distance(k, &t, p.team.shorts_weight));
                }
            }
            c
        })
    };
    let members = |c: &team::TeamClusters, t: usize| -> Vec<usize> {
        (0..kits.len()).filter(|&i| c.team[i] == Some(t)).collect()
    };
    let mut left_out = off_pitch.clone();
    let mut clusters = split(&left_out);
    // A "team" of at most four tracklets (a referee, two assistants, a fourth official), at
    // least two and half of them standing on a touchline, is the officials' colour, found as
    // a team because the other team is barely seen (hidden in a crowd or under the broadcast
    // graphics): split again without them.
    if let Some(c) = &clusters {
        for t in 0..2 {
            let members = members(c, t);
            let walkers = members
                .iter()
                .filter(|&&i| {
                    places[i].is_some_and(|pl| pl.touchline_share >= p.role.assistant_share)
                })
                .count();
            if members.len() <= MAX_OFFICIALS && walkers >= 2 && 2 * walkers >= members.len() {
                for &i in &members {
                    left_out[i] = true;
                }
                clusters = split(&left_out);
                break;
            }
        }
    }
    // A "team" of at most four tracklets while five or more others share a kit outside both
    // teams: the few are the officials (or staff) seen long, the many a team seen briefly
    // (a team shown only at a set piece late in the clip weighs less than a referee seen in
    // every frame). Split again without the few, and keep that split when its new team holds
    // none of the other team's tracklets, more than the officials could be, in a kit at least
    // `StillRoleParams::team_start_separation_delta_e` (20) from the other team's.
    if let Some(c) = &clusters {
        let sizes = [members(c, 0).len(), members(c, 1).len()];
        let few = usize::from(sizes[1] < sizes[0]);
        if sizes[few] <= MAX_OFFICIALS {
            let mut trial = left_out.clone();
            for &i in &members(c, few) {
                trial[i] = true;
            }
            if let Some(n) = split(&trial) {
                let kept = members(c, 1 - few);
                let held = |t: usize| kept.iter().filter(|&&i| n.team[i] == Some(t)).count();
                let fresh_team = usize::from(held(1) < held(0));
                let fresh = members(&n, fresh_team).len();
                // ... and a kit of its own: not shaded members of the kept team.
                let apart = team::kit_distance(
                    &n.centres[fresh_team],
                    &n.centres[1 - fresh_team],
                    p.team.shorts_weight,
                ) >= p.role.still.team_start_separation_delta_e;
                if held(fresh_team) == 0 && fresh > MAX_OFFICIALS && apart {
                    clusters = Some(n);
                }
            }
        }
    }
    // Roles: team members are players; outlier kits are named by role::assign_outlier_roles.
    let mut roles = vec![Role::Player; tracklets.len()];
    let mut team_index: Vec<Option<usize>> = vec![None; tracklets.len()];
    if let Some(c) = &clusters {
        let outliers: Vec<usize> = (0..tracklets.len())
            .filter(|&i| kits[i].is_some() && c.team[i].is_none())
            .collect();
        let out_kits: Vec<KitDescriptor> = outliers.iter().map(|&i| kits[i].unwrap()).collect();
        let out_places: Vec<Option<TrackletPlace>> = outliers.iter().map(|&i| places[i]).collect();
        let out_odd: Vec<f32> = outliers
            .iter()
            .map(|&i| c.distances[i][0].min(c.distances[i][1]))
            .collect();
        let out_roles = role::assign_outlier_roles(&out_kits, &out_places, Some(&out_odd), &p.role);
        team_index.clone_from(&c.team);
        for (&i, r) in outliers.iter().zip(out_roles) {
            match r {
                Some(r) => roles[i] = r,
                // Beyond the lines and no referee: staff.
                None if off_pitch[i] => roles[i] = Role::Other,
                // Not an odd kit after all: the nearer team.
                None => {
                    let d = c.distances[i];
                    team_index[i] = Some(if d[0] <= d[1] { 0 } else { 1 });
                }
            }
        }
    }
    if let Some(given) = roles_given {
        for (i, r) in given.iter().enumerate().take(roles.len()) {
            roles[i] = *r;
            if *r == Role::Player && team_index[i].is_none() {
                team_index[i] = clusters
                    .as_ref()
                    .filter(|_| kits[i].is_some())
                    .map(|c| usize::from(c.distances[i][1] < c.distances[i][0]));
            }
        }
    }
    let keeper_x: Vec<Option<f64>> = places.iter().map(|pl| pl.map(|pl| pl.median_x_m)).collect();
    let mut attrs = with_sides(tracklets, &roles, &team_index, &keeper_x, &p.team);
    for (a, t) in attrs.iter_mut().zip(tracklets) {
        if a.role == Role::Player {
            a.jersey = jersey::vote_number(&t.reads, t.observations, &p.jersey);
        }
    }
    attrs
}

/// The kit descriptor of each tracklet, the shadow gain taken against the median grass
/// luminance beside all of them.
fn kit_descriptors(tracklets: &[TrackletEvidence]) -> Vec<Option<KitDescriptor>> {
    let reference = reference_grass_luminance(tracklets);
    tracklets
        .iter()
        .map(|t| kit_descriptor(&t.kits, reference))
        .collect()
}

/// Role and team side of each tracklet (no number): a player of team index k is on the side
/// of that team, the team defending the left goal found by who stands goal-side of whom
/// ([`team::left_team_goal_side`]; the teams' mean pitch x when no frame shows both teams or
/// the votes cancel out; their image x in a clip without any camera); a goalkeeper on the side
/// of the goal he stands in (`keeper_x[i]`, pitch x; x > 0 is the right side, as in role.rs).
fn with_sides(
    tracklets: &[TrackletEvidence],
    roles: &[Role],
    team_index: &[Option<usize>],
    keeper_x: &[Option<f64>],
    p: &TeamParams,
) -> Vec<Attributes> {
    let players = || {
        tracklets
            .iter()
            .enumerate()
            .filter(|(i, _)| roles[*i] == Role::Player)
            .filter_map(|(i, t)| team_index[i].map(|k| (k, t)))
    };
    let pitch_places: Vec<(u32, usize, [f64; 2])> = players()
        .flat_map(|(k, t)| t.places.iter().map(move |(f, q)| (*f, k, *q)))
        .collect();
    let left = if pitch_places.is_empty() {
        // No camera anywhere in the clip: the team seen further left in the image is called
        // left (right only for a main camera's view; such a clip has no pitch positions, so
        // this names the split of overlays, never a scored prediction).
        let image_points: Vec<(u32, usize, f64)> = players()
            .flat_map(|(k, t)| t.image_x.iter().map(move |(f, x)| (*f, k, *x)))
            .collect();
        team::left_team(&image_points)
    } else {
        team::left_team_goal_side(&pitch_places, p.side_pair_radius_m).or_else(|| {
            let pitch_x: Vec<(u32, usize, f64)> = pitch_places
                .iter()
                .map(|(f, k, q)| (*f, *k, q[0]))
                .collect();
            team::left_team(&pitch_x)
        })
    };
    (0..tracklets.len())
        .map(|i| {
            let team = match roles[i] {
                Role::Player => match (team_index[i], left) {
                    (Some(k), Some(l)) => Some(if k == l { Team::Left } else { Team::Right }),
                    _ => None,
                },
                Role::Goalkeeper => {
                    keeper_x[i].map(|x| if x > 0.0 { Team::Right } else { Team::Left })
                }
                _ => None,
            };
            Attributes::new(roles[i], team, None)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use colour::srgb_to_linear;

    /// One detection of a still: a shirt colour (sRGB, with some spread by `k`) and a place.
    fn athlete(rgb: [u8; 3], k: u8, place: Option<[f64; 2]>, image_x: f64) -> TrackletEvidence {
        let c = rgb.map(|v| srgb_to_linear(v.saturating_add(k % 7)));
        TrackletEvidence {
            kits: vec![KitSample {
                shirt_linear: c,
                shorts_linear: None,
                grass_luminance: Some(0.2),
                shirt_pixels: 40,
            }],
            places: place.map(|q| (1, q)).into_iter().collect(),
            image_x: vec![(1, image_x)],
            reads: Vec::new(),
            observations: 1,
        }
    }

    /// A tracklet of `n` detections in frames `first..first + n`, kit `rgb` (spread by the
    /// frame), walking from `from` by `step` metres a frame.
    fn tracklet(
        rgb: [u8; 3],
        n: u32,
        first: u32,
        from: [f64; 2],
        step: [f64; 2],
    ) -> TrackletEvidence {
        let frames = first..first + n;
        TrackletEvidence {
            kits: frames
                .clone()
                .map(|f| KitSample {
                    shirt_linear: rgb.map(|v| srgb_to_linear(v.saturating_add((f % 5) as u8))),
                    shorts_linear: None,
                    grass_luminance: Some(0.2),
                    shirt_pixels: 40,
                })
                .collect(),
            places: frames
                .clone()
                .map(|f| {
                    let t = (f - first) as f64;
                    (f, [from[0] + step[0] * t, from[1] + step[1] * t])
                })
                .collect(),
            image_x: frames.clone().map(|f| (f, 500.0)).collect(),
            reads: Vec::new(),
            observations: n as usize,
        }
    }

    #[test]
    fn officials_and_staff_seen_long_are_no_team_beside_a_team_barely_seen() {
        let (blue, sky, yellow, grey) =
            ([30, 60, 200], [120, 180, 230], [230, 220, 30], [60, 60, 60]);
        let mut t = Vec::new();
        // Blue: six players seen long, at the left of the right half... the team seen most.
        for i in 0..6 {
            t.push(tracklet(
                blue,
                60,
                0,
                [10.0 + 3.0 * i as f64, -10.0 + 4.0 * i as f64],
                [0.05, 0.0],
            ));
        }
        // Sky blue: two players seen briefly, deeper (defending the right goal).
        t.push(tracklet(sky, 6, 0, [30.0, 0.0], [0.05, 0.0]));
        t.push(tracklet(sky, 5, 20, [32.0, 5.0], [0.05, 0.0]));
        // Yellow officials seen throughout: the referee in open play, two assistants on the
        // touchlines (barely moving in a short clip).
        t.push(tracklet(yellow, 60, 0, [15.0, 8.0], [0.1, 0.0]));
        t.push(tracklet(yellow, 60, 0, [20.0, 34.5], [0.01, 0.0]));
        t.push(tracklet(yellow, 60, 0, [-20.0, -34.5], [0.01, 0.0]));
        // A steward beyond the near touchline, seen in every frame.
        t.push(tracklet(grey, 80, 0, [5.0, 37.5], [0.0, 0.0]));
        let attrs = identify_tracklets(&t, None, &IdentifyParams::default());
        for (i, a) in attrs.iter().enumerate().take(6) {
            assert_eq!(
                (a.role, a.team),
                (Role::Player, Some(Team::Left)),
                "blue {i}"
            );
        }
        for (i, a) in attrs.iter().enumerate().skip(6).take(2) {
            assert_eq!(
                (a.role, a.team),
                (Role::Player, Some(Team::Right)),
                "sky {i}"
            );
        }
        for (i, a) in attrs.iter().enumerate().skip(8).take(3) {
            assert_eq!((a.role, a.team), (Role::Referee, None), "official {i}");
        }
        assert_eq!((attrs[11].role, attrs[11].team), (Role::Other, None));
    }

    #[test]
    fn a_team_shown_only_at_the_end_is_a_team_not_the_officials_seen_throughout() {
        let (blue, grey, black) = ([40, 110, 210], [150, 150, 160], [20, 20, 24]);
        let mut t = Vec::new();
        // Blue attack the left goal, seen throughout; grey defend it, seen only in the last 30
        // frames, goal-side of the blue players there.
        for i in 0..6 {
            let y = -10.0 + 4.0 * i as f64;
            t.push(tracklet(blue, 150, 0, [-38.0, y], [0.0, 0.0]));
            t.push(tracklet(grey, 30, 120, [-43.0, y + 1.0], [0.0, 0.0]));
        }
        // The referee and the fourth official in black, seen in every frame: more kit samples
        // than the grey team, but only two of them.
        t.push(tracklet(black, 150, 0, [-25.0, 8.0], [0.05, 0.0]));
        t.push(tracklet(black, 150, 0, [0.0, -30.0], [0.0, 0.0]));
        let attrs = identify_tracklets(&t, None, &IdentifyParams::default());
        for (i, a) in attrs.iter().enumerate().take(12) {
            let want = if i % 2 == 0 { Team::Right } else { Team::Left };
            assert_eq!((a.role, a.team), (Role::Player, Some(want)), "athlete {i}");
        }
        for a in &attrs[12..] {
            assert_eq!((a.role, a.team), (Role::Referee, None));
        }
    }

    #[test]
    fn a_team_at_a_throw_in_is_still_a_team() {
        let (red, white, black) = ([200, 30, 40], [235, 235, 235], [20, 20, 20]);
        let mut t = Vec::new();
        // At a throw-in half of the red players stand by the near touchline.
        for i in 0..6 {
            let y = if i < 3 { 33.5 } else { 20.0 };
            t.push(tracklet(
                red,
                40,
                0,
                [-20.0 + 2.0 * i as f64, y],
                [0.02, 0.0],
            ));
            t.push(tracklet(
                white,
                40,
                0,
                [-10.0 + 2.0 * i as f64, 25.0],
                [0.02, 0.0],
            ));
        }
        t.push(tracklet(black, 40, 0, [-12.0, 10.0], [0.1, 0.0]));
        let attrs = identify_tracklets(&t, None, &IdentifyParams::default());
        for (i, a) in attrs.iter().enumerate().take(12) {
            let want = if i % 2 == 0 { Team::Left } else { Team::Right };
            assert_eq!((a.role, a.team), (Role::Player, Some(want)), "athlete {i}");
        }
        assert_eq!(attrs[12].role, Role::Referee);
    }

    #[test]
    fn a_still_gives_teams_sides_one_keeper_and_one_referee() {
        let (red, blue) = ([200, 30, 40], [30, 60, 200]);
        let mut a = Vec::new();
        // Red plays on the left half, blue on the right.
        for i in 0..8u8 {
            let x = -5.0 - 4.0 * i as f64;
            a.push(athlete(red, i, Some([x, 3.0 * i as f64 - 10.0]), 500.0 + x));
            a.push(athlete(
                blue,
                i,
                Some([-x, 10.0 - 3.0 * i as f64]),
                500.0 - x,
            ));
        }
        a.push(athlete([230, 230, 30], 0, Some([-49.0, 1.0]), 100.0)); // keeper, left
        a.push(athlete([20, 20, 20], 0, Some([2.0, 5.0]), 500.0)); // referee
        let attrs = identify_still(&a, &IdentifyParams::default());
        for (i, at) in attrs.iter().take(16).enumerate() {
            let want = if i % 2 == 0 { Team::Left } else { Team::Right };
            assert_eq!(
                (at.role, at.team),
                (Role::Player, Some(want)),
                "athlete {i}"
            );
        }
        assert_eq!(
            (attrs[16].role, attrs[16].team),
            (Role::Goalkeeper, Some(Team::Left))
        );
        assert_eq!((attrs[17].role, attrs[17].team), (Role::Referee, None));
        // Without a camera the sides come from the image, the oddest kit is the referee and no
        // one is a keeper.
        for t in &mut a {
            t.places.clear();
        }
        let attrs = identify_still(&a, &IdentifyParams::default());
        assert_eq!(attrs[0].team, Some(Team::Left));
        assert_eq!(attrs[1].team, Some(Team::Right));
        assert!(attrs.iter().all(|t| t.role != Role::Goalkeeper));
        assert_eq!(attrs.iter().filter(|t| t.role == Role::Referee).count(), 1);
    }
}
