//! The typed game state that flows between stages and into the dataset writer.
//!
//! A [`GameState`] is a clip's worth of [`FrameState`]s; each frame holds the athletes seen in
//! it as [`AthleteState`]s: image box, pitch position, identity ([`Attributes`]) and track id.

use std::fmt;
use std::str::FromStr;

use crate::geom::{ImageBox, PitchBox};

/// What an annotated object is. `Ball` appears in ground truth and is never scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    Player,
    Goalkeeper,
    Referee,
    Other,
    Ball,
}

/// Team side as the dataset defines it: the team defending the goal on the left of the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Team {
    Left,
    Right,
}

/// A jersey number, 0..=10000 (the official evaluator's bound), written as a plain decimal
/// string without leading zeros.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JerseyNumber(u16);

/// Why a text is not a role, team or jersey number.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum AttributeError {
    #[error("unknown role {0:?} (expected player, goalkeeper, referee, other or ball)")]
    Role(String),
    #[error("unknown team {0:?} (expected left, right or null)")]
    Team(String),
    #[error("jersey {0:?} is not a decimal number from 0 to 10000 without leading zeros")]
    Jersey(String),
}

impl Role {
    pub const ALL: [Role; 5] = [
        Role::Player,
        Role::Goalkeeper,
        Role::Referee,
        Role::Other,
        Role::Ball,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Role::Player => "player",
            Role::Goalkeeper => "goalkeeper",
            Role::Referee => "referee",
            Role::Other => "other",
            Role::Ball => "ball",
        }
    }

    /// The `category_id` the writer uses for this role (the evaluator never reads it).
    pub fn category_id(self) -> u32 {
        match self {
            Role::Player => 1,
            Role::Goalkeeper => 2,
            Role::Referee => 3,
            Role::Ball => 4,
            Role::Other => 7,
        }
    }
}

impl FromStr for Role {
    type Err = AttributeError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Role::ALL
            .iter()
            .copied()
            .find(|r| r.as_str() == s)
            .ok_or_else(|| AttributeError::Role(s.to_string()))
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Team {
    pub fn as_str(self) -> &'static str {
        match self {
            Team::Left => "left",
            Team::Right => "right",
        }
    }

    pub fn other(self) -> Team {
        match self {
            Team::Left => Team::Right,
            Team::Right => Team::Left,
        }
    }
}

impl FromStr for Team {
    type Err = AttributeError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "left" => Ok(Team::Left),
            "right" => Ok(Team::Right),
            _ => Err(AttributeError::Team(s.to_string())),
        }
    }
}

impl fmt::Display for Team {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl JerseyNumber {
    /// Largest number the official evaluator accepts.
    pub const MAX: u16 = 10000;

    pub fn new(n: u16) -> Result<Self, AttributeError> {
        if n <= Self::MAX {
            Ok(JerseyNumber(n))
        } else {
            Err(AttributeError::Jersey(n.to_string()))
        }
    }

    pub fn value(self) -> u16 {
        self.0
    }
}

impl FromStr for JerseyNumber {
    type Err = AttributeError;
    /// Accepts exactly the canonical decimal form ("7", "10", "0"): the official evaluator
    /// compares jerseys as strings, so "07" would silently never match "7".
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = || AttributeError::Jersey(s.to_string());
        if s.is_empty() || s.len() > 5 || !s.bytes().all(|b| b.is_ascii_digit()) {
            return Err(err());
        }
        if s.len() > 1 && s.starts_with('0') {
            return Err(err());
        }
        let n: u16 = s.parse().map_err(|_| err())?;
        JerseyNumber::new(n).map_err(|_| err())
    }
}

impl fmt::Display for JerseyNumber {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The identity of an athlete as the dataset annotates it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Attributes {
    pub role: Role,
    pub team: Option<Team>,
    pub jersey: Option<JerseyNumber>,
}

impl Attributes {
    pub fn new(role: Role, team: Option<Team>, jersey: Option<JerseyNumber>) -> Self {
        Attributes { role, team, jersey }
    }
}

/// One athlete (or ball) in one frame: where it is and who it is.
#[derive(Debug, Clone, PartialEq)]
pub struct AthleteState {
    /// Track identity, unique within a frame.
    pub track_id: u64,
    pub attributes: Attributes,
    /// Position on the pitch; `None` where the frame has no calibration.
    pub pitch: Option<PitchBox>,
    /// Box in the image, where known.
    pub image_box: Option<ImageBox>,
    /// Detection confidence in [0, 1], where known.
    pub confidence: Option<f64>,
}

/// Everything known about one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameState {
    /// 1-based frame number within the clip.
    pub frame: u32,
    pub athletes: Vec<AthleteState>,
}

/// The game state of a whole clip: one entry per frame that has any athlete, in frame order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GameState {
    pub frames: Vec<FrameState>,
}

/// A detector's output in one frame: a box and a confidence in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    pub image_box: ImageBox,
    pub score: f64,
}

/// One observation of a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// 1-based frame number.
    pub frame: u32,
    pub image_box: Option<ImageBox>,
    pub pitch: Option<PitchBox>,
    pub confidence: Option<f64>,
}

/// An athlete followed over time, with one identity for the whole track.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub track_id: u64,
    pub attributes: Attributes,
    /// Observations in increasing frame order, at most one per frame.
    pub points: Vec<TrackPoint>,
}

impl GameState {
    /// The game state of a set of tracks: every observation becomes an athlete in its frame.
    /// Frames come out in increasing order, athletes within a frame in track order.
    pub fn from_tracks(tracks: &[Track]) -> GameState {
        GameState::from_observations(tracks.iter().flat_map(|t| {
            t.points.iter().map(move |p| {
                (
                    p.frame,
                    AthleteState {
                        track_id: t.track_id,
                        attributes: t.attributes,
                        pitch: p.pitch,
                        image_box: p.image_box,
                        confidence: p.confidence,
                    },
                )
            })
        }))
    }

    /// The game state of (frame, athlete) observations: frames in increasing order, athletes
    /// within a frame in the order given.
    pub fn from_observations(obs: impl IntoIterator<Item = (u32, AthleteState)>) -> GameState {
        let mut by_frame: std::collections::BTreeMap<u32, Vec<AthleteState>> = Default::default();
        for (frame, a) in obs {
            by_frame.entry(frame).or_default().push(a);
        }
        GameState {
            frames: by_frame
                .into_iter()
                .map(|(frame, athletes)| FrameState { frame, athletes })
                .collect(),
        }
    }

    /// The tracks of this game state, by track id. A track whose attributes change between
    /// frames keeps those of its first observation.
    pub fn tracks(&self) -> Vec<Track> {
        let mut by_id: std::collections::BTreeMap<u64, Track> = Default::default();
        for f in &self.frames {
            for a in &f.athletes {
                by_id
                    .entry(a.track_id)
                    .or_insert_with(|| Track {
                        track_id: a.track_id,
                        attributes: a.attributes,
                        points: Vec::new(),
                    })
                    .points
                    .push(TrackPoint {
                        frame: f.frame,
                        image_box: a.image_box,
                        pitch: a.pitch,
                        confidence: a.confidence,
                    });
            }
        }
        let mut tracks: Vec<Track> = by_id.into_values().collect();
        for t in &mut tracks {
            t.points.sort_by_key(|p| p.frame);
        }
        tracks
    }

    /// Number of athlete observations over the clip.
    pub fn num_observations(&self) -> usize {
        self.frames.iter().map(|f| f.athletes.len()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_and_teams_round_trip_through_text() {
        for r in Role::ALL {
            assert_eq!(r.as_str().parse::<Role>().unwrap(), r);
        }
        assert!("Player".parse::<Role>().is_err());
        assert!("goalkeepers".parse::<Role>().is_err());
        assert_eq!("left".parse::<Team>().unwrap(), Team::Left);
        assert!("nan".parse::<Team>().is_err());
        assert_eq!(Team::Left.other(), Team::Right);
    }

    #[test]
    fn tracks_and_game_state_convert_both_ways() {
        use crate::geom::{PitchBox, PitchPoint};
        let attrs = Attributes::new(
            Role::Player,
            Some(Team::Left),
            Some(JerseyNumber::new(9).unwrap()),
        );
        let point = |frame, x| TrackPoint {
            frame,
            image_box: Some(ImageBox::new(x, 0.0, 10.0, 30.0)),
            pitch: Some(PitchBox::at(PitchPoint::new(x, 1.0))),
            confidence: Some(0.9),
        };
        let tracks = vec![
            Track {
                track_id: 3,
                attributes: attrs,
                points: vec![point(1, 0.0), point(2, 1.0)],
            },
            Track {
                track_id: 8,
                attributes: Attributes::new(Role::Referee, None, None),
                points: vec![point(2, 5.0), point(4, 6.0)],
            },
        ];
        let gs = GameState::from_tracks(&tracks);
        assert_eq!(
            gs.frames.iter().map(|f| f.frame).collect::<Vec<_>>(),
            vec![1, 2, 4]
        );
        assert_eq!(gs.frames[1].athletes.len(), 2);
        assert_eq!(gs.num_observations(), 4);
        assert_eq!(gs.tracks(), tracks);
    }

    #[test]
    fn jerseys_accept_only_canonical_decimals() {
        assert_eq!("7".parse::<JerseyNumber>().unwrap().value(), 7);
        assert_eq!("0".parse::<JerseyNumber>().unwrap().value(), 0);
        assert_eq!(
            "10000".parse::<JerseyNumber>().unwrap().to_string(),
            "10000"
        );
        for bad in [
            "", "07", "-1", "7a", " 7", "10001", "99999", "1e3", "123456",
        ] {
            assert!(bad.parse::<JerseyNumber>().is_err(), "{bad:?} accepted");
        }
    }
}

mod serde_impls {
    //! Text forms in JSON: roles and teams as lower-case strings, jerseys as decimal strings.
    use super::*;
    use serde::de::{self, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    macro_rules! text_serde {
        ($t:ty, $expect:literal) => {
            impl Serialize for $t {
                fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                    s.collect_str(self)
                }
            }
            impl<'de> Deserialize<'de> for $t {
                fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                    struct V;
                    impl<'de> Visitor<'de> for V {
                        type Value = $t;
                        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                            f.write_str($expect)
                        }
                        fn visit_str<E: de::Error>(self, v: &str) -> Result<$t, E> {
                            v.parse().map_err(E::custom)
                        }
                    }
                    d.deserialize_str(V)
                }
            }
        };
    }

    text_serde!(
        Role,
        "a role string (player, goalkeeper, referee, other or ball)"
    );
    text_serde!(Team, "a team string (left or right) or null");
    text_serde!(
        JerseyNumber,
        "a jersey number as a decimal string (\"7\") or null"
    );
}
