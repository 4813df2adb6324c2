//! Identification figures apart from GS-HOTA: how often the team side and the role of a
//! detected athlete are right, and how well jersey numbers are given per tracklet.
//!
//! Predictions are matched to the ground truth per frame by box IoU (>= 0.5, most matches,
//! then largest IoU sum: [`super::detection::match_image`]); the figures count matched pairs
//! only, so detection misses do not enter them. Attributes are compared as written (no
//! normalisation), except that teams are only compared for annotated players and goalkeepers.
//! Jersey, per tracklet: a prediction track "gives" the number most of its records carry (null
//! when most carry none); it is right when the ground-truth track it overlaps most (matched
//! records) has that number. A ground-truth track whose number is annotated is "found" when at
//! least half of its matched records carry the right number.

use std::collections::{BTreeMap, HashMap};

use super::detection::{match_image, DetectionBox};
use crate::dataset::{ImageId, PersonRecord};
use crate::state::{JerseyNumber, Role};

/// Counts of one or more sequences.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AttributeCounts {
    /// Matched pairs.
    pub matched: u64,
    /// Annotated athletes (ball left out) without a match.
    pub unmatched_gt: u64,
    /// Matched pairs whose annotated role is player or goalkeeper, and of those with the team
    /// right.
    pub team_total: u64,
    pub team_right: u64,
    /// Matched pairs with the role right.
    pub role_right: u64,
    /// Matched pairs of annotated players with a number, and of those with the right number /
    /// a wrong number / none.
    pub numbered_pairs: u64,
    pub numbered_right: u64,
    pub numbered_wrong: u64,
    /// Matched pairs of annotated players without a number that carry one.
    pub unnumbered_pairs: u64,
    pub unnumbered_given: u64,
    /// Prediction tracks that give a number, and of those the right one.
    pub tracks_given: u64,
    pub tracks_given_right: u64,
    /// Annotated player tracks with a number, and of those found.
    pub tracks_numbered: u64,
    pub tracks_found: u64,
}

impl AttributeCounts {
    pub fn merge(&mut self, o: &AttributeCounts) {
        self.matched += o.matched;
        self.unmatched_gt += o.unmatched_gt;
        self.team_total += o.team_total;
        self.team_right += o.team_right;
        self.role_right += o.role_right;
        self.numbered_pairs += o.numbered_pairs;
        self.numbered_right += o.numbered_right;
        self.numbered_wrong += o.numbered_wrong;
        self.unnumbered_pairs += o.unnumbered_pairs;
        self.unnumbered_given += o.unnumbered_given;
        self.tracks_given += o.tracks_given;
        self.tracks_given_right += o.tracks_given_right;
        self.tracks_numbered += o.tracks_numbered;
        self.tracks_found += o.tracks_found;
    }

    fn share(a: u64, b: u64) -> f64 {
        if b == 0 {
            f64::NAN
        } else {
            a as f64 / b as f64
        }
    }

    /// Team side accuracy over matched players and goalkeepers (NaN without any).
    pub fn team_accuracy(&self) -> f64 {
        Self::share(self.team_right, self.team_total)
    }

    pub fn role_accuracy(&self) -> f64 {
        Self::share(self.role_right, self.matched)
    }

    /// Share of number-giving tracks with the right number.
    pub fn jersey_precision(&self) -> f64 {
        Self::share(self.tracks_given_right, self.tracks_given)
    }

    /// Share of numbered annotated tracks found.
    pub fn jersey_recall(&self) -> f64 {
        Self::share(self.tracks_found, self.tracks_numbered)
    }
}

fn majority<T: Copy + Eq + std::hash::Hash + Ord>(votes: impl Iterator<Item = T>) -> Option<T> {
    let mut count: HashMap<T, usize> = HashMap::new();
    for v in votes {
        *count.entry(v).or_default() += 1;
    }
    count
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map(|(v, _)| v)
}

/// The figures of one sequence. Records without a box or with an unreadable image id are left
/// out; ground-truth balls are left out.
pub fn attribute_counts(gt: &[PersonRecord], pred: &[PersonRecord]) -> AttributeCounts {
    let mut frames: BTreeMap<u32, (Vec<&PersonRecord>, Vec<&PersonRecord>)> = BTreeMap::new();
    for r in gt.iter().filter(|r| r.attributes.role != Role::Ball) {
        if let (Some(id), Some(_)) = (ImageId::parse(&r.image_id), &r.bbox_image) {
            frames.entry(id.frame).or_default().0.push(r);
        }
    }
    for r in pred {
        if let (Some(id), Some(_)) = (ImageId::parse(&r.image_id), &r.bbox_image) {
            frames.entry(id.frame).or_default().1.push(r);
        }
    }
    let mut c = AttributeCounts::default();
    // (gt track, pred track) pairs, one per matched record pair.
    let mut pairs: Vec<(&PersonRecord, &PersonRecord)> = Vec::new();
    for (g, p) in frames.values() {
        let boxes = |v: &[&PersonRecord]| -> Vec<DetectionBox> {
            v.iter()
                .map(|r| DetectionBox::new(r.bbox_image.as_ref().expect("filtered").to_box(), None))
                .collect()
        };
        let m = match_image(&boxes(g), &boxes(p), 0.5);
        c.unmatched_gt += (g.len() - m.len()) as u64;
        for mm in m {
            pairs.push((g[mm.gt_index], p[mm.pred_index]));
        }
    }
    for (g, p) in &pairs {
        let (ga, pa) = (g.attributes, p.attributes);
        c.matched += 1;
        c.role_right += u64::from(ga.role == pa.role);
        if matches!(ga.role, Role::Player | Role::Goalkeeper) {
            c.team_total += 1;
            c.team_right += u64::from(ga.team == pa.team);
        }
        if ga.role == Role::Player {
            match ga.jersey {
                Some(j) => {
                    c.numbered_pairs += 1;
                    match pa.jersey {
                        Some(k) if k == j => c.numbered_right += 1,
                        Some(_) => c.numbered_wrong += 1,
                        None => {}
                    }
                }
                None => {
                    c.unnumbered_pairs += 1;
                    c.unnumbered_given += u64::from(pa.jersey.is_some());
                }
            }
        }
    }
    // Per-track numbers.
    let track_number = |records: &mut dyn Iterator<Item = &PersonRecord>| -> Option<JerseyNumber> {
        majority(records.map(|r| r.attributes.jersey)).flatten()
    };
    let mut gt_tracks: BTreeMap<u64, Vec<&PersonRecord>> = BTreeMap::new();
    for r in gt.iter().filter(|r| r.attributes.role != Role::Ball) {
        gt_tracks.entry(r.track_id).or_default().push(r);
    }
    let gt_number: BTreeMap<u64, (Option<JerseyNumber>, Role)> = gt_tracks
        .iter()
        .map(|(id, v)| {
            let role = majority(v.iter().map(|r| r.attributes.role)).unwrap_or(Role::Other);
            (*id, (track_number(&mut v.iter().copied()), role))
        })
        .collect();
    let mut pred_tracks: BTreeMap<u64, Vec<&PersonRecord>> = BTreeMap::new();
    for r in pred {
        pred_tracks.entry(r.track_id).or_default().push(r);
    }
    for (id, v) in &pred_tracks {
        let Some(given) = track_number(&mut v.iter().copied()) else {
            continue;
        };
        c.tracks_given += 1;
        let overlapped = majority(
            pairs
                .iter()
                .filter(|(_, p)| p.track_id == *id)
                .map(|(g, _)| g.track_id),
        );
        if overlapped
            .and_then(|g| gt_number.get(&g))
            .is_some_and(|(n, _)| *n == Some(given))
        {
            c.tracks_given_right += 1;
        }
    }
    for (id, (number, role)) in &gt_number {
        let (Some(n), Role::Player) = (number, role) else {
            continue;
        };
        c.tracks_numbered += 1;
        let mine: Vec<_> = pairs.iter().filter(|(g, _)| g.track_id == *id).collect();
        let right = mine
            .iter()
            .filter(|(_, p)| p.attributes.jersey == Some(*n))
            .count();
        if !mine.is_empty() && 2 * right >= mine.len() {
            c.tracks_found += 1;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{BboxImage, RecordAttributes};
    use crate::geom::ImageBox;
    use crate::state::Team;

    fn rec(
        frame: u32,
        track: u64,
        x: f64,
        role: Role,
        team: Option<Team>,
        jersey: Option<u16>,
    ) -> PersonRecord {
        PersonRecord {
            id: None,
            image_id: ImageId::new(crate::dataset::Split::Valid, 1, frame).to_string(),
            track_id: track,
            supercategory: "object".into(),
            category_id: serde_json::from_str("1").unwrap(),
            attributes: RecordAttributes {
                role,
                team,
                jersey: jersey.map(|j| JerseyNumber::new(j).unwrap()),
            },
            bbox_image: Some(BboxImage::from_box(&ImageBox::new(x, 10.0, 20.0, 50.0))),
            bbox_pitch: None,
            confidence: None,
        }
    }

    #[test]
    fn counts_of_a_small_case() {
        let l = Some(Team::Left);
        let r = Some(Team::Right);
        let mut gt = Vec::new();
        let mut pred = Vec::new();
        for f in 1..=4 {
            gt.push(rec(f, 1, 0.0, Role::Player, l, Some(7)));
            gt.push(rec(f, 2, 100.0, Role::Player, r, None));
            gt.push(rec(f, 3, 200.0, Role::Referee, None, None));
            // Track 10 reads 7 right; track 11 gives 9 to a player without a number (wrong);
            // track 12 calls the referee a player on frame 1.
            pred.push(rec(f, 10, 1.0, Role::Player, l, Some(7)));
            pred.push(rec(
                f,
                11,
                101.0,
                Role::Player,
                if f == 4 { l } else { r },
                Some(9),
            ));
            pred.push(rec(
                f,
                12,
                201.0,
                if f == 1 { Role::Player } else { Role::Referee },
                None,
                None,
            ));
        }
        let c = attribute_counts(&gt, &pred);
        assert_eq!(c.matched, 12);
        assert_eq!(c.unmatched_gt, 0);
        assert_eq!((c.team_right, c.team_total), (7, 8));
        assert_eq!(c.role_right, 11);
        assert_eq!(
            (c.numbered_pairs, c.numbered_right, c.numbered_wrong),
            (4, 4, 0)
        );
        assert_eq!((c.unnumbered_pairs, c.unnumbered_given), (4, 4));
        assert_eq!((c.tracks_given, c.tracks_given_right), (2, 1));
        assert_eq!((c.tracks_numbered, c.tracks_found), (1, 1));
        assert!((c.jersey_precision() - 0.5).abs() < 1e-12);
        // No predictions: nothing matched, the numbered track not found.
        let c = attribute_counts(&gt, &[]);
        assert_eq!(
            (c.matched, c.unmatched_gt, c.tracks_found, c.tracks_numbered),
            (0, 12, 0, 1)
        );
        assert!(c.team_accuracy().is_nan());
    }
}
