//! Two teams from the kit colours of a clip's tracklets, plus the kits that belong to neither
//! (goalkeepers, referees, staff), and which team defends the left goal.
//!
//! Method: a trimmed two-means in CIELAB (shirt colour, shorts colour at a lower weight). Every
//! pair of tracklets (at least `min_start_separation_delta_e` apart) is tried as the two
//! starting centres and scored by the weighted sum of
//! squared distances to the nearer centre, each distance capped at the trimming radius, so a
//! handful of odd kits cannot pull a centre (an exhaustive, deterministic start instead of
//! random restarts: a clip has tens of tracklets). Lloyd steps on the points within the radius
//! refine the centres. A tracklet farther than the outlier distance from both centres is an
//! outlier kit. The side: who stands goal-side of whom ([`left_team_goal_side`]): in every local
//! pair of opponents the player of the team defending the left goal tends to stand at the
//! smaller pitch x (without pitch positions: the teams' mean image x per frame).

use super::colour::delta_e;

/// Settings of [`cluster_teams`] and of the side vote [`left_team_goal_side`].
#[derive(Debug, Clone, PartialEq)]
pub struct TeamParams {
    /// Weight of the shorts colour difference against the shirt's; default 0.5.
    pub shorts_weight: f32,
    /// Distances are capped at this radius in the start search and only points inside it move
    /// the centres, delta E; default 14.
    pub trim_radius_delta_e: f32,
    /// A tracklet at least this far from both team centres is an outlier kit, delta E (the
    /// larger of this and `outlier_spread_factor` times the team's median spread); default 8.
    pub outlier_distance_delta_e: f32,
    /// See `outlier_distance_delta_e`; default 3.5.
    pub outlier_spread_factor: f32,
    /// Tracklets with fewer kit samples are never outliers (their colour is too uncertain):
    /// they join the nearer team; default 5 (capped at the longest tracklet's count, so that
    /// single images still have outliers).
    pub min_samples_for_outlier: usize,
    /// Lloyd refinement steps; default 10.
    pub refine_steps: usize,
    /// Two starting kits closer than this are not tried as the two teams, delta E; default 0
    /// (every pair tried). [`crate::identify::identify_still`] uses 20: a frame gives one
    /// noisy sample per athlete, and a start splitting one team into its light and shaded
    /// shirts, leaving the other team as outliers, can then explain the samples best. When no
    /// pair is that far apart, every pair is tried.
    pub min_start_separation_delta_e: f32,
    /// Pairs of opponents vote on the team sides with a weight falling off over this distance
    /// ([`left_team_goal_side`]), metres; default 7 (a marker's reach: beyond it two players
    /// stand in different parts of the play and their order says little).
    pub side_pair_radius_m: f64,
}

impl Default for TeamParams {
    fn default() -> Self {
        TeamParams {
            shorts_weight: 0.5,
            trim_radius_delta_e: 14.0,
            outlier_distance_delta_e: 8.0,
            outlier_spread_factor: 3.5,
            min_samples_for_outlier: 5,
            refine_steps: 10,
            min_start_separation_delta_e: 0.0,
            side_pair_radius_m: 7.0,
        }
    }
}

/// The kit of one tracklet: median shirt and shorts colours (CIELAB, shadow gain applied) over
/// its detections.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KitDescriptor {
    pub shirt_lab: [f32; 3],
    pub shorts_lab: Option<[f32; 3]>,
    /// Kit samples behind the medians.
    pub samples: usize,
}

/// Kit distance: shirt delta E combined with the weighted shorts delta E when both have one.
pub fn kit_distance(a: &KitDescriptor, b: &KitDescriptor, shorts_weight: f32) -> f32 {
    let shirt = delta_e(&a.shirt_lab, &b.shirt_lab);
    match (a.shorts_lab, b.shorts_lab) {
        (Some(x), Some(y)) => {
            let s = shorts_weight * delta_e(&x, &y);
            (shirt * shirt + s * s).sqrt()
        }
        _ => shirt,
    }
}

/// The two teams found among the tracklets.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamClusters {
    /// The team kits (cluster centres).
    pub centres: [KitDescriptor; 2],
    /// Per tracklet: the team index (0 or 1), or None for an outlier kit (and for tracklets
    /// without a kit descriptor).
    pub team: Vec<Option<usize>>,
    /// Per tracklet: distances to the two centres (infinite without a descriptor).
    pub distances: Vec<[f32; 2]>,
}

fn weighted_centre(members: &[(&KitDescriptor, f64)]) -> Option<KitDescriptor> {
    let total: f64 = members.iter().map(|m| m.1).sum();
    if total <= 0.0 {
        return None;
    }
    let mut shirt = [0f64; 3];
    let mut shorts = [0f64; 3];
    let mut shorts_w = 0.0;
    for (d, w) in members {
        for (acc, v) in shirt.iter_mut().zip(d.shirt_lab) {
            *acc += v as f64 * w;
        }
        if let Some(s) = d.shorts_lab {
            for (acc, v) in shorts.iter_mut().zip(s) {
                *acc += v as f64 * w;
            }
            shorts_w += w;
        }
    }
    Some(KitDescriptor {
        shirt_lab: shirt.map(|v| (v / total) as f32),
        shorts_lab: (shorts_w > 0.0).then(|| shorts.map(|v| (v / shorts_w) as f32)),
        samples: members.iter().map(|m| m.0.samples).sum(),
    })
}

fn weighted_median(mut v: Vec<(f32, f64)>) -> f32 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = v.iter().map(|x| x.1).sum();
    let mut acc = 0.0;
    for (x, w) in &v {
        acc += w;
        if acc >= total / 2.0 {
            return *x;
        }
    }
    v[v.len() - 1].0
}

/// Clusters tracklet kits into two teams and outliers. `weights` (e.g. detections per
/// tracklet) scale each tracklet's pull on the centres. None when fewer than two tracklets have
/// a descriptor.
pub fn cluster_teams(
    kits: &[Option<KitDescriptor>],
    weights: &[f64],
    p: &TeamParams,
) -> Option<TeamClusters> {
    let idx: Vec<usize> = (0..kits.len()).filter(|&i| kits[i].is_some()).collect();
    if idx.len() < 2 {
        return None;
    }
    let kit = |i: usize| kits[i].as_ref().expect("filtered");
    let w = |i: usize| weights.get(i).copied().unwrap_or(1.0).max(0.0);
    let dist = |a: &KitDescriptor, b: &KitDescriptor| kit_distance(a, b, p.shorts_weight);
    let cap2 = p.trim_radius_delta_e * p.trim_radius_delta_e;
    // Exhaustive start: the pair of tracklets that best explains the others.
    let mut best: Option<(f64, usize, usize)> = None;
    let widest = idx
        .iter()
        .enumerate()
        .flat_map(|(a_pos, &a)| idx[a_pos + 1..].iter().map(move |&b| (a, b)))
        .map(|(a, b)| dist(kit(a), kit(b)))
        .fold(0f32, f32::max);
    let separation = if widest >= p.min_start_separation_delta_e {
        p.min_start_separation_delta_e.max(1e-3)
    } else {
        1e-3
    };
    for (a_pos, &a) in idx.iter().enumerate() {
        for &b in &idx[a_pos + 1..] {
            if dist(kit(a), kit(b)) < separation {
                continue;
            }
            let cost: f64 = idx
                .iter()
                .map(|&k| {
                    let d = dist(kit(k), kit(a)).min(dist(kit(k), kit(b)));
                    w(k) * (d * d).min(cap2) as f64
                })
                .sum();
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, a, b));
            }
        }
    }
    let (_, a, b) = best?;
    let mut centres = [*kit(a), *kit(b)];
    for _ in 0..p.refine_steps {
        let mut members: [Vec<(&KitDescriptor, f64)>; 2] = [Vec::new(), Vec::new()];
        for &k in &idx {
            let d = [dist(kit(k), &centres[0]), dist(kit(k), &centres[1])];
            let t = if d[0] <= d[1] { 0 } else { 1 };
            if d[t] <= p.trim_radius_delta_e {
                members[t].push((kit(k), w(k)));
            }
        }
        let next = [
            weighted_centre(&members[0]).unwrap_or(centres[0]),
            weighted_centre(&members[1]).unwrap_or(centres[1]),
        ];
        let moved = dist(&next[0], &centres[0]) + dist(&next[1], &centres[1]);
        centres = next;
        if moved < 1e-3 {
            break;
        }
    }
    let distances: Vec<[f32; 2]> = kits
        .iter()
        .map(|k| match k {
            Some(k) => [dist(k, &centres[0]), dist(k, &centres[1])],
            None => [f32::INFINITY; 2],
        })
        .collect();
    // Each team's spread: weighted median distance of its members.
    let spread: Vec<f32> = (0..2)
        .map(|t| {
            weighted_median(
                idx.iter()
                    .filter(|&&k| {
                        let d = distances[k];
                        (if d[0] <= d[1] { 0 } else { 1 }) == t && d[t] <= p.trim_radius_delta_e
                    })
                    .map(|&k| (distances[k][t], w(k)))
                    .collect(),
            )
        })
        .collect();
    // In a clip of single frames every tracklet has one sample: the sample limit cannot
    // exceed what the longest tracklet has.
    let min_samples = p
        .min_samples_for_outlier
        .min(idx.iter().map(|&i| kit(i).samples).max().unwrap_or(0));
    let team = kits
        .iter()
        .enumerate()
        .map(|(i, k)| {
            let k = k.as_ref()?;
            let d = distances[i];
            let t = if d[0] <= d[1] { 0 } else { 1 };
            let limit = p
                .outlier_distance_delta_e
                .max(p.outlier_spread_factor * spread[t]);
            (d[t] < limit || k.samples < min_samples).then_some(t)
        })
        .collect();
    Some(TeamClusters {
        centres,
        team,
        distances,
    })
}

/// Which team index (0 or 1) defends the left goal, from `(frame, team, pitch x)` of the
/// teams' athletes: the median over frames (where both teams are seen) of the difference of the
/// per-frame mean x. Frames with one team only fall back to the overall mean. None without
/// positions of both teams.
pub fn left_team(points: &[(u32, usize, f64)]) -> Option<usize> {
    use std::collections::BTreeMap;
    let mut by_frame: BTreeMap<u32, [(f64, usize); 2]> = BTreeMap::new();
    let mut total = [(0.0, 0usize); 2];
    for &(f, t, x) in points {
        if t > 1 || !x.is_finite() {
            continue;
        }
        let e = by_frame.entry(f).or_insert([(0.0, 0); 2]);
        e[t].0 += x;
        e[t].1 += 1;
        total[t].0 += x;
        total[t].1 += 1;
    }
    let mut diffs: Vec<f64> = by_frame
        .values()
        .filter(|e| e[0].1 > 0 && e[1].1 > 0)
        .map(|e| e[0].0 / e[0].1 as f64 - e[1].0 / e[1].1 as f64)
        .collect();
    let d = if diffs.is_empty() {
        if total[0].1 == 0 || total[1].1 == 0 {
            return None;
        }
        total[0].0 / total[0].1 as f64 - total[1].0 / total[1].1 as f64
    } else {
        diffs.sort_by(f64::total_cmp);
        diffs[diffs.len() / 2]
    };
    Some(if d <= 0.0 { 0 } else { 1 })
}

/// Which team index (0 or 1) defends the left goal, from `(frame, team, pitch position)` of the
/// teams' athletes, by who stands goal-side of whom: an athlete marks the opponent next to him
/// from the side of his own goal, and the attacker waits in front of the defender, so in every
/// local pair of opponents the player of the team defending the left goal tends to stand at
/// the smaller pitch x, at both ends of the pitch and in midfield. Every pair of opponents in
/// one frame votes `clamp((x1 - x0) / 2 m, -1, 1)` (for team 0 standing left) weighted by
/// `exp(-d^2 / (2 r^2))` of their distance `d`, `r` = `pair_radius_m`. Unlike the teams' mean
/// x, a team seen only through one midfielder while the other crowds a penalty box does not
/// flip the sides. None when no frame shows both teams or the votes cancel out.
pub fn left_team_goal_side(points: &[(u32, usize, [f64; 2])], pair_radius_m: f64) -> Option<usize> {
    use std::collections::BTreeMap;
    let mut by_frame: BTreeMap<u32, [Vec<[f64; 2]>; 2]> = BTreeMap::new();
    for &(f, t, q) in points {
        if t > 1 || !q[0].is_finite() || !q[1].is_finite() {
            continue;
        }
        by_frame.entry(f).or_default()[t].push(q);
    }
    let two_r2 = 2.0 * pair_radius_m * pair_radius_m;
    // The votes for and against, each summed from the smallest: the same sums whatever the
    // team labels or the pitch's orientation, so that the answer flips exactly with them.
    let (mut pro, mut con) = (Vec::new(), Vec::new());
    for [a, b] in by_frame.values() {
        for p in a {
            for q in b {
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                let v = (-d2 / two_r2).exp() * ((q[0] - p[0]) / 2.0).clamp(-1.0, 1.0);
                if v > 0.0 {
                    pro.push(v);
                } else if v < 0.0 {
                    con.push(-v);
                }
            }
        }
    }
    let sum = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.into_iter().sum::<f64>()
    };
    let vote = sum(pro) - sum(con);
    if vote > 0.0 {
        Some(0)
    } else if vote < 0.0 {
        Some(1)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use proptest::prelude::*;

    fn kit(l: f32, a: f32, b: f32) -> Option<KitDescriptor> {
        Some(KitDescriptor {
            shirt_lab: [l, a, b],
            shorts_lab: None,
            samples: 50,
        })
    }

    /// Ten tracklets per team around two kits, plus the given outliers, with noise.
    fn clip(
        t0: [f32; 3],
        t1: [f32; 3],
        outliers: &[[f32; 3]],
        seed: u64,
    ) -> Vec<Option<KitDescriptor>> {
        let mut r = Rng::new(seed);
        let mut v = Vec::new();
        for _ in 0..10 {
            for t in [t0, t1] {
                v.push(kit(
                    t[0] + r.range(-3.0, 3.0) as f32,
                    t[1] + r.range(-2.0, 2.0) as f32,
                    t[2] + r.range(-2.0, 2.0) as f32,
                ));
            }
        }
        for o in outliers {
            v.push(kit(o[0], o[1], o[2]));
        }
        v
    }

    #[test]
    fn white_against_light_grey_with_a_referee_and_goalkeepers() {
        // White (L 93) vs light grey (L 78): delta E 15, the hardest pair of the palette.
        let white = [93.0, 0.0, 0.0];
        let grey = [78.0, 0.0, -1.5];
        let outliers = [
            [10.0, 0.0, 0.0],
            [10.5, 0.5, 0.0],
            [80.0, -70.0, 60.0],
            [88.0, -5.0, 80.0],
        ];
        let kits = clip(white, grey, &outliers, 3);
        let weights = vec![1.0; kits.len()];
        let c = cluster_teams(&kits, &weights, &TeamParams::default()).expect("clusters");
        let first = c.team[0].expect("team");
        for i in 0..20 {
            let want = if i % 2 == 0 { first } else { 1 - first };
            assert_eq!(c.team[i], Some(want), "tracklet {i}: {:?}", c.distances[i]);
        }
        for i in 20..24 {
            assert_eq!(c.team[i], None, "outlier {i}: {:?}", c.distances[i]);
        }
    }

    #[test]
    fn short_tracklets_are_never_outliers_and_missing_kits_have_no_team() {
        let mut kits = clip([50.0, 60.0, 40.0], [30.0, 10.0, -50.0], &[], 5);
        kits.push(Some(KitDescriptor {
            shirt_lab: [90.0, -60.0, 70.0],
            shorts_lab: None,
            samples: 2,
        }));
        kits.push(None);
        let c = cluster_teams(&kits, &vec![1.0; kits.len()], &TeamParams::default()).unwrap();
        assert!(c.team[20].is_some());
        assert_eq!(c.team[21], None);
        assert!(cluster_teams(
            &[kit(1.0, 2.0, 3.0), None],
            &[1.0, 1.0],
            &TeamParams::default()
        )
        .is_none());
    }

    /// Team 0 defends the left goal: two defenders goal-side in its box in the first frames,
    /// then only a midfielder far up the pitch; team 1's four attackers stay in the box.
    fn crowded_box() -> Vec<(u32, usize, [f64; 2])> {
        let mut pts = Vec::new();
        for f in 1..=20 {
            pts.push((f, 0, [-24.0, 5.0]));
            if f <= 5 {
                pts.push((f, 0, [-46.0, 3.0]));
                pts.push((f, 0, [-46.0, -3.0]));
            }
            for y in [-6.0, -2.0, 2.0, 6.0] {
                pts.push((f, 1, [-41.0, y]));
            }
        }
        pts
    }

    #[test]
    fn a_team_seen_through_one_midfielder_beside_a_crowded_box_keeps_its_side() {
        let pts = crowded_box();
        let x: Vec<(u32, usize, f64)> = pts.iter().map(|(f, t, q)| (*f, *t, q[0])).collect();
        // The mean x says team 1 (in every frame team 0's mean x is right of the attackers').
        assert_eq!(left_team(&x), Some(1));
        assert_eq!(left_team_goal_side(&pts, 7.0), Some(0));
        assert_eq!(left_team_goal_side(&pts[..1], 7.0), None);
    }

    #[test]
    fn left_team_from_the_median_frame() {
        // Team 1 is left of team 0 in most frames; one frame with a wild value does not flip it.
        let mut pts = Vec::new();
        for f in 0..10u32 {
            pts.push((f, 0, 5.0));
            pts.push((f, 1, -5.0));
        }
        pts.push((3, 0, -400.0));
        assert_eq!(left_team(&pts), Some(1));
        assert_eq!(left_team(&[(1, 0, 3.0), (2, 1, 9.0)]), Some(0));
        assert_eq!(left_team(&[(1, 0, 3.0)]), None);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// Relabelling-invariant: the partition does not depend on the tracklet order.
        #[test]
        fn partition_does_not_depend_on_order(seed in 0u64..1000, shift in 0usize..22) {
            let kits = clip([60.0, 50.0, 30.0], [40.0, -20.0, -40.0], &[[15.0, 0.0, 0.0]], seed);
            let n = kits.len();
            let w = vec![1.0; n];
            let a = cluster_teams(&kits, &w, &TeamParams::default()).unwrap();
            let rotated: Vec<_> = (0..n).map(|i| kits[(i + shift) % n]).collect();
            let b = cluster_teams(&rotated, &w, &TeamParams::default()).unwrap();
            for i in 0..n {
                for j in 0..n {
                    let same_a = a.team[i].is_some() && a.team[i] == a.team[j];
                    let same_b = b.team[(i + n - shift) % n].is_some()
                        && b.team[(i + n - shift) % n] == b.team[(j + n - shift) % n];
                    prop_assert_eq!(same_a, same_b);
                }
            }
        }

        /// The goal-side vote is antisymmetric: mirrored along the halfway line, or with the
        /// team labels swapped, the other team defends the left goal; rotating the pitch half
        /// a turn about the centre spot does both and changes nothing.
        #[test]
        fn goal_side_mirrors_and_relabels(
            pts in proptest::collection::vec(
                (1u32..6, 0usize..2, -52.5f64..52.5, -34.0f64..34.0), 2..30),
            radius in 2.0f64..20.0,
        ) {
            let pts: Vec<(u32, usize, [f64; 2])> =
                pts.into_iter().map(|(f, t, x, y)| (f, t, [x, y])).collect();
            let mirrored: Vec<_> = pts.iter().map(|(f, t, q)| (*f, *t, [-q[0], q[1]])).collect();
            let swapped: Vec<_> = pts.iter().map(|(f, t, q)| (*f, 1 - *t, *q)).collect();
            let turned: Vec<_> = pts.iter().map(|(f, t, q)| (*f, 1 - *t, [-q[0], -q[1]])).collect();
            let a = left_team_goal_side(&pts, radius);
            let other = a.map(|t| 1 - t);
            prop_assert_eq!(left_team_goal_side(&mirrored, radius), other);
            prop_assert_eq!(left_team_goal_side(&swapped, radius), other);
            prop_assert_eq!(left_team_goal_side(&turned, radius), a);
        }
    }
}
