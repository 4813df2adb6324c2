//! Ground-truth oracles: any stage of the pipeline replaced by a SoccerNet sequence's
//! annotations, so the other stages are measured alone (the paper's module ablation).
//!
//! - calibration: the annotated camera of each frame (frames without one have none);
//! - detection: the annotated person boxes (the ball left out), placed on the pitch by the
//!   annotated `bbox_pitch` when calibration is an oracle too, else through the frame's camera;
//! - tracking: the annotated boxes with their track ids (implies detection);
//! - team, role, jersey: per track, the majority attribute of the annotated persons it covers
//!   (matched per frame by box IoU >= 0.5; by track id under the tracking oracle).

use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;

use crate::dataset::{ImageId, Labels};
use crate::geom::{Camera, ImageBox, PitchBox};
use crate::state::{Attributes, JerseyNumber, Role, Team, Track};

/// Which stages are replaced by ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Oracles {
    pub calibration: bool,
    pub detection: bool,
    pub tracking: bool,
    pub team: bool,
    pub role: bool,
    pub jersey: bool,
}

impl Oracles {
    pub const NAMES: [&'static str; 6] = [
        "calibration",
        "detection",
        "tracking",
        "team",
        "role",
        "jersey",
    ];

    pub fn any(&self) -> bool {
        self.names().next().is_some()
    }

    /// The oracle stages by name, in pipeline order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        let on = [
            self.calibration,
            self.detection,
            self.tracking,
            self.team,
            self.role,
            self.jersey,
        ];
        Self::NAMES
            .into_iter()
            .zip(on)
            .filter(|(_, o)| *o)
            .map(|(n, _)| n)
    }

    /// Detection comes from the ground truth (asked for, or implied by tracking).
    pub fn gt_boxes(&self) -> bool {
        self.detection || self.tracking
    }
}

impl FromStr for Oracles {
    type Err = String;

    /// A comma-separated list of stage names ("" or "none": no oracle).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut o = Oracles::default();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            match name {
                "none" => {}
                "calibration" => o.calibration = true,
                "detection" => o.detection = true,
                "tracking" => o.tracking = true,
                "team" => o.team = true,
                "role" => o.role = true,
                "jersey" => o.jersey = true,
                other => {
                    return Err(format!(
                        "unknown oracle stage {other:?} (expected a comma-separated list of {})",
                        Self::NAMES.join(", ")
                    ))
                }
            }
        }
        Ok(o)
    }
}

impl fmt::Display for Oracles {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.names().collect();
        if names.is_empty() {
            f.write_str("none")
        } else {
            f.write_str(&names.join(","))
        }
    }
}

/// One annotated athlete in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GtPerson {
    pub track_id: u64,
    pub attributes: Attributes,
    pub image_box: Option<ImageBox>,
    pub pitch: Option<PitchBox>,
}

/// The annotations of one frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GtFrame {
    pub camera: Option<Camera>,
    /// Athletes (the ball is left out).
    pub persons: Vec<GtPerson>,
}

/// A sequence's annotations by frame position (`frames[0]` is frame 1).
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    pub frames: Vec<GtFrame>,
}

impl GroundTruth {
    /// The annotations of the first `n_frames` frames (image ids beyond are dropped).
    pub fn from_labels(labels: &Labels, n_frames: usize) -> GroundTruth {
        let mut frames = vec![GtFrame::default(); n_frames];
        let slot = |image_id: &str| {
            let id = ImageId::parse(image_id)?;
            (id.frame as usize).checked_sub(1).filter(|i| *i < n_frames)
        };
        for c in &labels.cameras {
            if let Some(i) = slot(&c.image_id) {
                frames[i].camera = Some(c.parameters.clone());
            }
        }
        for p in &labels.persons {
            if p.supercategory != "object" || p.attributes.role == Role::Ball {
                continue;
            }
            if let Some(i) = slot(&p.image_id) {
                let a = p.attributes;
                frames[i].persons.push(GtPerson {
                    track_id: p.track_id,
                    attributes: Attributes::new(a.role, a.team, a.jersey),
                    image_box: p.bbox_image.as_ref().map(|b| b.to_box()),
                    pitch: p
                        .bbox_pitch
                        .as_ref()
                        .filter(|b| b.is_finite())
                        .map(|b| b.to_pitch_box()),
                });
            }
        }
        GroundTruth { frames }
    }

    /// Frames with an annotated camera.
    pub fn cameras(&self) -> Vec<Option<Camera>> {
        self.frames.iter().map(|f| f.camera.clone()).collect()
    }
}

fn majority<T: Copy + Eq + std::hash::Hash + Ord>(votes: &[T]) -> Option<T> {
    let mut count: HashMap<T, usize> = HashMap::new();
    for v in votes {
        *count.entry(*v).or_default() += 1;
    }
    // Ties go to the smallest value, so the result does not depend on hashing.
    count
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map(|(v, _)| v)
}

/// The annotated attributes covered by a track: per point, the annotated person of that frame
/// with the same track id (`by_id`) or the largest box IoU >= 0.5; then the majority role, team
/// and jersey separately. None when the track covers nobody.
pub fn track_attributes(track: &Track, gt: &GroundTruth, by_id: bool) -> Option<Attributes> {
    let mut roles: Vec<Role> = Vec::new();
    let mut teams: Vec<Option<Team>> = Vec::new();
    let mut jerseys: Vec<Option<JerseyNumber>> = Vec::new();
    for pt in &track.points {
        let Some(frame) = (pt.frame as usize)
            .checked_sub(1)
            .and_then(|i| gt.frames.get(i))
        else {
            continue;
        };
        let hit = if by_id {
            frame.persons.iter().find(|p| p.track_id == track.track_id)
        } else {
            let Some(b) = pt.image_box else { continue };
            frame
                .persons
                .iter()
                .filter_map(|p| Some((p, p.image_box?.iou(&b))))
                .filter(|(_, iou)| *iou >= 0.5)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(p, _)| p)
        };
        if let Some(p) = hit {
            roles.push(p.attributes.role);
            teams.push(p.attributes.team);
            jerseys.push(p.attributes.jersey);
        }
    }
    Some(Attributes::new(
        majority(&roles)?,
        majority(&teams)?,
        majority(&jerseys)?,
    ))
}

/// Replaces the attributes the oracles ask for by the annotated ones (tracks that cover no
/// annotated person keep theirs).
pub fn apply_attribute_oracles(tracks: &mut [Track], gt: &GroundTruth, oracles: &Oracles) {
    if !(oracles.team || oracles.role || oracles.jersey) {
        return;
    }
    for t in tracks.iter_mut() {
        let Some(truth) = track_attributes(t, gt, oracles.tracking) else {
            continue;
        };
        if oracles.role {
            t.attributes.role = truth.role;
        }
        if oracles.team {
            t.attributes.team = truth.team;
        }
        if oracles.jersey {
            t.attributes.jersey = truth.jersey;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::TrackPoint;

    #[test]
    fn parse_and_print() {
        let o: Oracles = "calibration, tracking,jersey".parse().unwrap();
        assert!(o.calibration && o.tracking && o.jersey && !o.detection && !o.team && !o.role);
        assert!(o.gt_boxes());
        assert_eq!(o.to_string(), "calibration,tracking,jersey");
        assert_eq!("none".parse::<Oracles>().unwrap(), Oracles::default());
        assert_eq!(Oracles::default().to_string(), "none");
        let e = "calibration,teams".parse::<Oracles>().unwrap_err();
        assert!(e.contains("\"teams\""), "{e}");
    }

    fn person(id: u64, x: f64, role: Role, jersey: Option<u16>) -> GtPerson {
        GtPerson {
            track_id: id,
            attributes: Attributes::new(
                role,
                Some(Team::Left),
                jersey.map(|j| JerseyNumber::new(j).unwrap()),
            ),
            image_box: Some(ImageBox::new(x, 100.0, 20.0, 60.0)),
            pitch: None,
        }
    }

    #[test]
    fn attributes_by_majority_of_matched_persons() {
        let gt = GroundTruth {
            frames: (0..5)
                .map(|f| GtFrame {
                    camera: None,
                    persons: vec![
                        person(7, 100.0, Role::Player, Some(9)),
                        // Frame 5: the track drifts onto another athlete.
                        person(8, if f == 4 { 300.0 } else { 400.0 }, Role::Referee, None),
                    ],
                })
                .collect(),
        };
        let track = Track {
            track_id: 1,
            attributes: Attributes::new(Role::Player, None, None),
            points: (1..=5)
                .map(|f| TrackPoint {
                    frame: f,
                    image_box: Some(ImageBox::new(
                        if f == 5 { 302.0 } else { 101.0 },
                        101.0,
                        20.0,
                        60.0,
                    )),
                    pitch: None,
                    confidence: None,
                })
                .collect(),
        };
        let a = track_attributes(&track, &gt, false).unwrap();
        assert_eq!(a.role, Role::Player);
        assert_eq!(a.jersey, Some(JerseyNumber::new(9).unwrap()));
        // By id: track 1 is nobody.
        assert!(track_attributes(&track, &gt, true).is_none());
        let mut tracks = vec![track];
        let o: Oracles = "jersey".parse().unwrap();
        apply_attribute_oracles(&mut tracks, &gt, &o);
        assert_eq!(tracks[0].attributes.jersey.map(|j| j.value()), Some(9));
        assert_eq!(
            tracks[0].attributes.team, None,
            "team is not an oracle here"
        );
    }
}
