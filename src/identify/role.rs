//! Roles of the tracklets whose kit belongs to neither team: goalkeeper, referee (main referee
//! and assistants) or other (staff and anyone else beside the pitch).
//!
//! Method: the outlier kits are grouped by colour (single linkage). A group is the referees'
//! when one of its tracklets behaves like a referee: inside the pitch away from both goal areas'
//! depth (a main referee) or moving along a touchline (an assistant). Of the other outliers, one
//! that spends most of its time inside a penalty area is its side's goalkeeper (the deepest one
//! per side when several qualify); one that stands mostly beyond the lines is staff ("other");
//! what remains is on the pitch in a kit of its own, most likely a referee.

use super::team::{kit_distance, KitDescriptor};
use crate::state::Role;

/// Settings of [`assign_outlier_roles`] and [`TrackletPlace::of`].
#[derive(Debug, Clone, PartialEq)]
pub struct RoleParams {
    /// Outlier kits closer than this are one colour group, delta E; default 14.
    pub group_distance_delta_e: f32,
    /// Weight of the shorts in the grouping distance; default 0.5.
    pub shorts_weight: f32,
    /// The penalty areas grown by this margin count as "in the box", metres; default 2.
    pub box_margin_m: f64,
    /// A goalkeeper spends at least this share of its points in a penalty area; default 0.6.
    pub goalkeeper_box_share: f64,
    /// Beyond the touch or goal lines by more than this is "outside", metres; default 1.6
    /// (assistants run just outside the touchline, staff stand farther).
    pub outside_m: f64,
    /// Staff spend at least this share of their points outside; default 0.6.
    pub other_outside_share: f64,
    /// Within this distance of a touchline is "on the touchline", metres; default 2.5.
    pub touchline_band_m: f64,
    /// An assistant spends this share of its points on a touchline; default 0.7.
    pub assistant_share: f64,
    /// ... and moves along it at least this far (x range), metres; default 4.
    pub assistant_min_travel_m: f64,
    /// A main referee is inside the pitch, at least this far inside the touchlines, with this
    /// share of its points; default 4 m and 0.6.
    pub referee_inside_m: f64,
    pub referee_inside_share: f64,
    /// Roles of a single still ([`assign_still_roles`]).
    pub still: StillRoleParams,
}

/// Settings of [`assign_still_roles`]: the odd kits of one frame, each seen once.
#[derive(Debug, Clone, PartialEq)]
pub struct StillRoleParams {
    /// The two-means start of a still's team split needs two kits this far apart, delta E
    /// (`TeamParams::min_start_separation_delta_e` for stills); default 20.
    pub team_start_separation_delta_e: f32,
    /// A goalkeeper's kit is at least this far from both team kits, delta E; default 15.
    pub goalkeeper_delta_e: f32,
    /// ... he stands within this distance of his goal line, metres; default 22 (the penalty
    /// area's depth and a keeper stepping out of it) ...
    pub goalkeeper_reach_m: f64,
    /// ... and within this distance of the pitch's long axis, metres; default 25.
    pub goalkeeper_half_width_m: f64,
    /// The deepest such kit at least this far in front of the goal line is the keeper (the goal
    /// frame and net give detections on the line itself), else the deepest, metres; default
    /// 1.5.
    pub goalkeeper_line_gap_m: f64,
    /// The main referee's kit is at least this far from both team kits, delta E; default 25.
    pub referee_delta_e: f32,
    /// An assistant referee (within `RoleParams::touchline_band_m` of a touchline) has a kit at
    /// least this far from both team kits, delta E; default 25.
    pub assistant_delta_e: f32,
}

impl Default for StillRoleParams {
    fn default() -> Self {
        StillRoleParams {
            team_start_separation_delta_e: 20.0,
            goalkeeper_delta_e: 15.0,
            goalkeeper_reach_m: 22.0,
            goalkeeper_half_width_m: 25.0,
            goalkeeper_line_gap_m: 1.5,
            referee_delta_e: 25.0,
            assistant_delta_e: 25.0,
        }
    }
}

/// Roles of the athletes of one still: `odd_delta_e[i]` is how far athlete i's kit is from the
/// nearer team kit (None: no kit), `places[i]` his pitch position (None: not on a camera).
/// One frame gives one colour sample per athlete, too few to group odd kits as
/// [`assign_outlier_roles`] does over a clip, but a frame has at most one goalkeeper per side
/// and one main referee. So: anyone more than `RoleParams::outside_m` beyond the touch or goal
/// lines is other (staff, ball boys, photographers); per side, of the odd kits within the
/// goalkeeper's reach of that goal, the deepest is the goalkeeper; of the other odd kits inside
/// the pitch away from the touchlines (or without a position), the oddest is the main referee;
/// odd kits on a touchline band are assistants (referees); everyone else is a player.
pub fn assign_still_roles(
    odd_delta_e: &[Option<f32>],
    places: &[Option<[f64; 2]>],
    p: &RoleParams,
) -> Vec<Role> {
    let s = &p.still;
    let n = odd_delta_e.len();
    let place = |i: usize| places.get(i).copied().flatten();
    let outside = |q: [f64; 2]| {
        q[0].abs() > HALF_LENGTH_M + p.outside_m || q[1].abs() > HALF_WIDTH_M + p.outside_m
    };
    let mut roles: Vec<Role> = (0..n)
        .map(|i| {
            if place(i).is_some_and(outside) {
                Role::Other
            } else {
                Role::Player
            }
        })
        .collect();
    let odd = |i: usize, limit: f32| odd_delta_e[i].is_some_and(|d| d >= limit);
    for side in [-1.0f64, 1.0] {
        let keeper = (0..n)
            .filter(|&i| roles[i] == Role::Player && odd(i, s.goalkeeper_delta_e))
            .filter_map(|i| place(i).map(|q| (i, q)))
            .filter(|(_, q)| {
                q[0] * side > 0.0
                    && q[0].abs() >= HALF_LENGTH_M - s.goalkeeper_reach_m
                    && q[1].abs() <= s.goalkeeper_half_width_m
            })
            .max_by(|a, b| {
                let off_line = |q: &[f64; 2]| q[0].abs() <= HALF_LENGTH_M - s.goalkeeper_line_gap_m;
                off_line(&a.1)
                    .cmp(&off_line(&b.1))
                    .then(a.1[0].abs().total_cmp(&b.1[0].abs()))
                    .then(b.0.cmp(&a.0))
            });
        if let Some((i, _)) = keeper {
            roles[i] = Role::Goalkeeper;
        }
    }
    let on_band =
        |i: usize| place(i).is_some_and(|q| q[1].abs() >= HALF_WIDTH_M - p.touchline_band_m);
    let inside = |i: usize| place(i).is_none_or(|q| q[0].abs() <= HALF_LENGTH_M && !on_band(i));
    let referee = (0..n)
        .filter(|&i| roles[i] == Role::Player && inside(i) && odd(i, s.referee_delta_e))
        .max_by(|&a, &b| {
            let d = |i: usize| odd_delta_e[i].unwrap_or(0.0);
            d(a).total_cmp(&d(b)).then(b.cmp(&a))
        });
    if let Some(i) = referee {
        roles[i] = Role::Referee;
    }
    for (i, r) in roles.iter_mut().enumerate() {
        if *r == Role::Player && on_band(i) && odd(i, s.assistant_delta_e) {
            *r = Role::Referee;
        }
    }
    roles
}

impl Default for RoleParams {
    fn default() -> Self {
        RoleParams {
            group_distance_delta_e: 14.0,
            shorts_weight: 0.5,
            box_margin_m: 2.0,
            goalkeeper_box_share: 0.6,
            outside_m: 1.6,
            other_outside_share: 0.6,
            touchline_band_m: 2.5,
            assistant_share: 0.7,
            assistant_min_travel_m: 4.0,
            referee_inside_m: 4.0,
            referee_inside_share: 0.6,
            still: StillRoleParams::default(),
        }
    }
}

const HALF_LENGTH_M: f64 = 52.5;
const HALF_WIDTH_M: f64 = 34.0;
const BOX_DEPTH_M: f64 = 16.5;
const BOX_HALF_WIDTH_M: f64 = 20.16;

/// Where a tracklet spends its time on the pitch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackletPlace {
    pub median_x_m: f64,
    pub median_y_m: f64,
    /// Share of points inside a penalty area (grown by the margin).
    pub box_share: f64,
    /// Share of points beyond the touch or goal lines by more than `outside_m`.
    pub outside_share: f64,
    /// Share of points within `touchline_band_m` of a touchline.
    pub touchline_share: f64,
    /// Share of points at least `referee_inside_m` inside the touchlines and outside both
    /// penalty areas.
    pub open_play_share: f64,
    /// Range of x (5th to 95th percentile), metres.
    pub x_travel_m: f64,
    /// First and last frame with a position.
    pub frames: (u32, u32),
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

impl TrackletPlace {
    /// The place of a tracklet from its (frame, pitch position) points; None without points.
    pub fn of(points: &[(u32, [f64; 2])], p: &RoleParams) -> Option<TrackletPlace> {
        let finite: Vec<&(u32, [f64; 2])> = points
            .iter()
            .filter(|q| q.1[0].is_finite() && q.1[1].is_finite())
            .collect();
        let pts: Vec<[f64; 2]> = finite.iter().map(|q| q.1).collect();
        if pts.is_empty() {
            return None;
        }
        let frames = (
            finite.iter().map(|q| q.0).min().unwrap_or(0),
            finite.iter().map(|q| q.0).max().unwrap_or(0),
        );
        let n = pts.len() as f64;
        let share = |f: &dyn Fn(&[f64; 2]) -> bool| pts.iter().filter(|q| f(q)).count() as f64 / n;
        let in_box = |q: &[f64; 2]| {
            q[0].abs() >= HALF_LENGTH_M - BOX_DEPTH_M - p.box_margin_m
                && q[0].abs() <= HALF_LENGTH_M + p.box_margin_m
                && q[1].abs() <= BOX_HALF_WIDTH_M + p.box_margin_m
        };
        let mut xs: Vec<f64> = pts.iter().map(|q| q[0]).collect();
        let mut ys: Vec<f64> = pts.iter().map(|q| q[1]).collect();
        xs.sort_by(f64::total_cmp);
        ys.sort_by(f64::total_cmp);
        Some(TrackletPlace {
            median_x_m: percentile(&xs, 0.5),
            median_y_m: percentile(&ys, 0.5),
            box_share: share(&in_box),
            outside_share: share(&|q| {
                q[1].abs() > HALF_WIDTH_M + p.outside_m || q[0].abs() > HALF_LENGTH_M + p.outside_m
            }),
            touchline_share: share(&|q| (q[1].abs() - HALF_WIDTH_M).abs() <= p.touchline_band_m),
            open_play_share: share(&|q| {
                q[1].abs() <= HALF_WIDTH_M - p.referee_inside_m && !in_box(q)
            }),
            x_travel_m: percentile(&xs, 0.95) - percentile(&xs, 0.05),
            frames,
        })
    }

    fn is_assistant_like(&self, p: &RoleParams) -> bool {
        self.touchline_share >= p.assistant_share && self.x_travel_m >= p.assistant_min_travel_m
    }

    fn is_main_referee_like(&self, p: &RoleParams) -> bool {
        self.open_play_share >= p.referee_inside_share
    }

    fn is_goalkeeper_like(&self, p: &RoleParams) -> bool {
        self.box_share >= p.goalkeeper_box_share
    }
}

/// Single-linkage colour groups of the given kits: a group index per kit.
fn colour_groups(kits: &[KitDescriptor], p: &RoleParams) -> Vec<usize> {
    let n = kits.len();
    let mut group: Vec<usize> = (0..n).collect();
    fn root(g: &mut [usize], mut i: usize) -> usize {
        while g[i] != i {
            g[i] = g[g[i]];
            i = g[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if kit_distance(&kits[i], &kits[j], p.shorts_weight) < p.group_distance_delta_e {
                let (a, b) = (root(&mut group, i), root(&mut group, j));
                group[a.max(b)] = a.min(b);
            }
        }
    }
    (0..n).map(|i| root(&mut group, i)).collect()
}

/// Roles of outlier-kit tracklets (`kits[i]` with `places[i]`; a tracklet without a place is a
/// referee if its colour group is the referees', else other). The referees of a match share
/// one kit: when referee-like tracklets fall into several colour groups, only one group is the
/// referees': one holding both an assistant walking a touchline and a referee in open play
/// first (two team members whose sleeves gave their colour can each look like a main referee,
/// and a winger can walk a touchline, but a full set of officials in one odd colour is rare
/// among players), then the largest (most tracklets, then, with `odd_delta_e`, the median
/// distance from the teams, then most samples); the others get None: not an odd kit after all,
/// but team members whose colour came out wrong (they rejoin the nearer team), except a kit at
/// least [`StillRoleParams::referee_delta_e`] from the teams that lies nearer a referee of the
/// chosen group than either team's kit: a referee seen in other light (a shadow), who stays a
/// referee.
///
/// `odd_delta_e[i]`, when given, is how far kit i lies from the nearer team kit: referees wear
/// a colour apart from both teams, so after a full referee team, a group whose median kit is
/// at least [`StillRoleParams::referee_delta_e`] from the teams comes before one closer to a
/// team (team members whose shirts came out shaded or mixed with a neighbour's form a group
/// beside their team's colour, and can outnumber a lone referee).
pub fn assign_outlier_roles(
    kits: &[KitDescriptor],
    places: &[Option<TrackletPlace>],
    odd_delta_e: Option<&[f32]>,
    p: &RoleParams,
) -> Vec<Option<Role>> {
    let groups = colour_groups(kits, p);
    let roles = first_roles(&groups, places, p);
    // (walks a touchline, referees in open play, tracklets, samples, distances from the
    // teams) of each referee-like group; the first two make a full referee team.
    type GroupSize = (bool, bool, usize, usize, Vec<f32>);
    let mut size: std::collections::BTreeMap<usize, GroupSize> = Default::default();
    for (i, r) in roles.iter().enumerate() {
        if *r == Some(Role::Referee) {
            let e = size.entry(groups[i]).or_default();
            let pl = places[i].as_ref();
            e.0 |= pl.is_some_and(|pl| pl.is_assistant_like(p));
            e.1 |= pl.is_some_and(|pl| pl.is_main_referee_like(p) && !pl.is_assistant_like(p));
            e.2 += 1;
            e.3 += kits[i].samples;
            if let Some(d) = odd_delta_e.and_then(|d| d.get(i)) {
                e.4.push(*d);
            }
        }
    }
    let main = size
        .into_iter()
        .map(|(g, mut s)| {
            s.4.sort_by(f32::total_cmp);
            let odd = s.4.get(s.4.len() / 2).copied().unwrap_or(0.0);
            let apart = odd >= p.still.referee_delta_e;
            // Kit distances in hundredths of delta E: a total order for the key.
            let odd_rank = (odd * 100.0).round() as i64;
            (
                (s.0 && s.1, apart, s.2, odd_rank, s.3, std::cmp::Reverse(g)),
                g,
            )
        })
        .max_by_key(|(key, _)| *key)
        .map(|(_, g)| g);
    // A referee-like kit of another group, at least `referee_delta_e` from the teams, that
    // lies nearer a referee of the main group than either team's kit is a referee seen in
    // other light (a shadow, a far camera): the referees' kit, not a team member's.
    let main_referees: Vec<usize> = (0..kits.len())
        .filter(|&j| Some(groups[j]) == main && roles[j] == Some(Role::Referee))
        .collect();
    let nearer_the_referees = |i: usize| {
        odd_delta_e.and_then(|d| d.get(i)).is_some_and(|d| {
            *d >= p.still.referee_delta_e
                && main_referees
                    .iter()
                    .any(|&j| kit_distance(&kits[i], &kits[j], p.shorts_weight) < *d)
        })
    };
    roles
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            r.filter(|r| *r != Role::Referee || Some(groups[i]) == main || nearer_the_referees(i))
        })
        .collect()
}

fn first_roles(
    groups: &[usize],
    places: &[Option<TrackletPlace>],
    p: &RoleParams,
) -> Vec<Option<Role>> {
    let n = groups.len();
    let referee_group: Vec<bool> = {
        let mut g = vec![false; n];
        for i in 0..n {
            if let Some(pl) = &places[i] {
                if pl.is_assistant_like(p)
                    || (pl.is_main_referee_like(p) && !pl.is_goalkeeper_like(p))
                {
                    g[groups[i]] = true;
                }
            }
        }
        g
    };
    // Goalkeepers per side: keeper-like tracklets (not of the referees' colour), deepest
    // first, each kept unless its time span overlaps one already kept (a team has one keeper
    // on the pitch; a fragmented keeper track gives disjoint spans).
    let mut keeper = vec![false; n];
    let mut misfit = vec![false; n];
    for side in 0..2 {
        let mut cands: Vec<(usize, f64)> = (0..n)
            .filter_map(|i| {
                let pl = places[i].as_ref()?;
                let ok = pl.is_goalkeeper_like(p)
                    && !referee_group[groups[i]]
                    && usize::from(pl.median_x_m > 0.0) == side;
                ok.then_some((i, pl.median_x_m.abs()))
            })
            .collect();
        cands.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let mut kept: Vec<(u32, u32)> = Vec::new();
        for (i, _) in cands {
            let span = places[i].as_ref().expect("filtered").frames;
            if kept.iter().any(|k| span.0 <= k.1 && k.0 <= span.1) {
                misfit[i] = true;
            } else {
                kept.push(span);
                keeper[i] = true;
            }
        }
    }
    (0..n)
        .map(|i| {
            if referee_group[groups[i]] {
                return Some(Role::Referee);
            }
            let Some(pl) = &places[i] else {
                return Some(Role::Other);
            };
            if keeper[i] {
                Some(Role::Goalkeeper)
            } else if misfit[i] {
                None
            } else if pl.outside_share >= p.other_outside_share {
                Some(Role::Other)
            } else {
                Some(Role::Referee)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kit(l: f32, a: f32, b: f32) -> KitDescriptor {
        KitDescriptor {
            shirt_lab: [l, a, b],
            shorts_lab: None,
            samples: 40,
        }
    }

    fn place(points: &[(u32, [f64; 2])]) -> Option<TrackletPlace> {
        TrackletPlace::of(points, &RoleParams::default())
    }

    /// Twenty frames (1..=20) walking from x0 to x1 at y.
    fn walk(x0: f64, x1: f64, y: f64) -> Vec<(u32, [f64; 2])> {
        (0..20)
            .map(|i| (i + 1, [x0 + (x1 - x0) * i as f64 / 19.0, y]))
            .collect()
    }

    #[test]
    fn keepers_referees_assistants_and_staff() {
        let black = kit(8.0, 0.0, 0.0);
        let kits = [
            kit(85.0, -70.0, 70.0), // keeper, left
            kit(60.0, 70.0, 60.0),  // keeper, right
            black,                  // referee in open play
            kit(9.0, 0.5, 0.0),     // assistant on the far touchline
            kit(8.5, 0.0, 0.5),     // assistant on the near touchline
            kit(30.0, 2.0, -8.0),   // staff beyond the near touchline
        ];
        let places = [
            place(&walk(-50.0, -47.0, 2.0)),
            place(&walk(49.0, 50.5, -3.0)),
            place(&walk(-10.0, 10.0, 5.0)),
            place(&walk(5.0, 30.0, -34.8)),
            place(&walk(-30.0, -8.0, 34.8)),
            place(&walk(-3.0, 3.0, 37.0)),
        ];
        let roles = assign_outlier_roles(&kits, &places, None, &RoleParams::default());
        assert_eq!(
            roles,
            [
                Role::Goalkeeper,
                Role::Goalkeeper,
                Role::Referee,
                Role::Referee,
                Role::Referee,
                Role::Other
            ]
            .map(Some)
        );
    }

    #[test]
    fn the_referee_is_the_kit_apart_from_the_teams_not_the_larger_group_beside_one() {
        // Three team members whose shirts came out dark (8-12 delta E from their team) make
        // one colour group in open play, outnumbering the lone referee in orange.
        let kits = [
            kit(18.0, 22.0, -43.0),
            kit(17.0, 21.0, -42.0),
            kit(15.0, 19.0, -38.0),
            kit(42.0, 41.0, 38.0),
        ];
        let places = [
            place(&walk(-20.0, -10.0, 5.0)),
            place(&walk(-15.0, -5.0, -8.0)),
            place(&walk(-25.0, -12.0, 10.0)),
            place(&walk(-30.0, -20.0, 9.0)),
        ];
        let odd = [8.0, 9.0, 12.0, 80.0];
        let p = RoleParams::default();
        let roles = assign_outlier_roles(&kits, &places, Some(&odd), &p);
        assert_eq!(roles, [None, None, None, Some(Role::Referee)]);
        // Without the distances the larger group is taken for the referees.
        let roles = assign_outlier_roles(&kits, &places, None, &p);
        assert_eq!(roles[3], None);
        assert!(roles[..3].iter().all(|r| *r == Some(Role::Referee)));
    }

    #[test]
    fn a_referee_in_the_shade_is_a_referee_and_a_shaded_player_seen_longer_is_not() {
        // The referee in yellow; a second official in the same yellow under a stadium shadow
        // (16 delta E darker: another colour group); a team member whose shirt came out dark
        // throughout, 30 delta E from his team and seen longer than the referee.
        let player = KitDescriptor {
            samples: 150,
            ..kit(26.0, 10.0, -36.0)
        };
        let kits = [kit(73.0, -1.0, 72.0), kit(62.0, -3.5, 61.0), player];
        let places = [
            place(&walk(-30.0, -25.0, 6.0)),
            place(&walk(-33.0, -30.0, -12.0)),
            place(&walk(-8.0, -2.0, 5.0)),
        ];
        let odd = [86.0, 72.0, 30.0];
        let p = RoleParams::default();
        assert!(kit_distance(&kits[0], &kits[1], p.shorts_weight) > p.group_distance_delta_e);
        let roles = assign_outlier_roles(&kits, &places, Some(&odd), &p);
        assert_eq!(roles, [Some(Role::Referee), Some(Role::Referee), None]);
    }

    #[test]
    fn a_referee_in_the_box_is_not_a_keeper_when_his_colour_is_the_referees() {
        let kits = [
            kit(8.0, 0.0, 0.0),
            kit(8.0, 0.0, 0.0),
            kit(80.0, -60.0, 60.0),
        ];
        let places = [
            place(&walk(38.0, 42.0, 6.0)),   // referee near the right box
            place(&walk(10.0, 40.0, -34.5)), // assistant: same kit
            place(&walk(50.0, 51.0, 0.0)),   // keeper
        ];
        let roles = assign_outlier_roles(&kits, &places, None, &RoleParams::default());
        assert_eq!(
            roles,
            [Role::Referee, Role::Referee, Role::Goalkeeper].map(Some)
        );
    }

    #[test]
    fn a_second_referee_colour_is_not_a_referee() {
        // Three referees in black; a lone blue tracklet in open play is a misfit, not a
        // referee.
        let kits = [
            kit(8.0, 0.0, 0.0),
            kit(8.5, 0.0, 0.0),
            kit(8.0, 0.5, 0.0),
            kit(40.0, 10.0, -40.0),
        ];
        let places = [
            place(&walk(-10.0, 10.0, 5.0)),
            place(&walk(10.0, 40.0, -34.5)),
            place(&walk(-40.0, -10.0, 34.5)),
            place(&walk(0.0, 10.0, 10.0)),
        ];
        let roles = assign_outlier_roles(&kits, &places, None, &RoleParams::default());
        assert_eq!(
            roles,
            vec![
                Some(Role::Referee),
                Some(Role::Referee),
                Some(Role::Referee),
                None
            ]
        );
    }

    #[test]
    fn the_referee_group_is_the_one_with_an_assistant() {
        // Two team members whose samples came out grey (more samples than the referees) look
        // like main referees; the yellow pair has an assistant on the touchline: it is the
        // referees', the grey pair rejoins the teams.
        let yellow = kit(88.0, -30.0, 82.0);
        let grey = KitDescriptor {
            samples: 300,
            ..kit(80.0, -11.0, 9.0)
        };
        let kits = [yellow, yellow, grey, grey];
        let places = [
            place(&walk(-10.0, 10.0, 5.0)),
            place(&walk(-40.0, -15.0, -34.8)),
            place(&walk(-15.0, -10.0, 17.0)),
            place(&walk(-20.0, -17.0, 4.0)),
        ];
        let roles = assign_outlier_roles(&kits, &places, None, &RoleParams::default());
        assert_eq!(
            roles,
            vec![Some(Role::Referee), Some(Role::Referee), None, None]
        );
    }

    #[test]
    fn one_keeper_at_a_time_per_side() {
        // Two keeper-like kits in the left box at the same time: the deeper is the keeper, the
        // other a misfit; a later fragment of the keeper (disjoint span) is a keeper too.
        let gk = kit(80.0, -60.0, 60.0);
        let kits = [gk, kit(40.0, 10.0, -40.0), gk];
        let later: Vec<(u32, [f64; 2])> = (30..40).map(|f| (f, [-50.0, 1.0])).collect();
        let places = [
            place(&walk(-51.0, -49.0, 0.0)),
            place(&walk(-45.0, -40.0, 5.0)),
            place(&later),
        ];
        let roles = assign_outlier_roles(&kits, &places, None, &RoleParams::default());
        assert_eq!(
            roles,
            vec![Some(Role::Goalkeeper), None, Some(Role::Goalkeeper)]
        );
    }

    #[test]
    fn still_roles_take_one_keeper_per_side_one_referee_and_the_assistants() {
        let p = RoleParams::default();
        let odd = [
            Some(3.0),  // player
            Some(40.0), // keeper, left, deepest odd kit there
            Some(30.0), // odd kit in the left box, less deep: a player
            Some(60.0), // the oddest inside: referee
            Some(35.0), // odd but not the oddest: player
            Some(50.0), // on the far touchline: assistant
            Some(10.0), // on the near touchline, a team kit: player
            None,       // no kit: player
            Some(45.0), // odd kit deep on the right, outside the reach: not a keeper
        ];
        let places = [
            Some([0.0, 0.0]),
            Some([-50.0, 2.0]),
            Some([-40.0, -5.0]),
            Some([5.0, 10.0]),
            Some([-10.0, 3.0]),
            Some([12.0, -34.5]),
            Some([3.0, 33.0]),
            Some([1.0, 1.0]),
            Some([20.0, 0.0]),
        ];
        let roles = assign_still_roles(&odd, &places, &p);
        use Role::*;
        assert_eq!(
            roles,
            vec![Player, Goalkeeper, Player, Referee, Player, Referee, Player, Player, Player]
        );
        // Someone behind the goal or beyond a touchline is other, however odd his kit, and
        // takes neither the keeper's nor the referee's place.
        let mut odd2 = odd.to_vec();
        let mut places2 = places.to_vec();
        odd2.push(Some(90.0));
        places2.push(Some([-55.0, 1.0])); // behind the left goal
        odd2.push(Some(95.0));
        places2.push(Some([0.0, 37.0])); // beyond the near touchline
        let roles2 = assign_still_roles(&odd2, &places2, &p);
        assert_eq!(&roles2[..9], &roles[..]);
        assert_eq!(&roles2[9..], &[Other, Other]);
        // Without positions only the oddest kit is named: the referee.
        let roles = assign_still_roles(&odd, &[None; 9], &p);
        assert_eq!(roles.iter().filter(|r| **r == Referee).count(), 1);
        assert_eq!(roles[3], Referee);
        assert!(!roles.contains(&Goalkeeper));
    }

    #[test]
    fn place_shares() {
        let pl = place(&walk(-52.0, -40.0, 0.0)).unwrap();
        assert!(pl.box_share > 0.99 && pl.outside_share == 0.0);
        assert!((pl.x_travel_m - 12.0).abs() < 1.5);
        assert_eq!(pl.frames, (1, 20));
        assert!(place(&[(3, [f64::NAN, 0.0])]).is_none());
    }
}
