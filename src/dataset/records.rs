//! The JSON records shared by ground truth annotations and predictions.

use serde::{Deserialize, Serialize};

use crate::geom::{ImageBox, PitchBox, PitchPoint};
use crate::state::{AthleteState, Attributes, JerseyNumber, Role, Team};

/// `bbox_image`: pixels, (x, y) the top-left corner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BboxImage {
    pub x: f64,
    pub y: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_center: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_center: Option<f64>,
    pub w: f64,
    pub h: f64,
}

impl BboxImage {
    /// The record of a box, with its centre filled in.
    pub fn from_box(b: &ImageBox) -> Self {
        let c = b.center();
        BboxImage {
            x: b.x_px,
            y: b.y_px,
            x_center: Some(c.x_px),
            y_center: Some(c.y_px),
            w: b.w_px,
            h: b.h_px,
        }
    }

    pub fn to_box(&self) -> ImageBox {
        ImageBox::new(self.x, self.y, self.w, self.h)
    }
}

/// `bbox_pitch`: the bottom edge of the box on the pitch, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BboxPitch {
    pub x_bottom_left: f64,
    pub y_bottom_left: f64,
    pub x_bottom_right: f64,
    pub y_bottom_right: f64,
    pub x_bottom_middle: f64,
    pub y_bottom_middle: f64,
}

impl BboxPitch {
    pub fn from_pitch_box(b: &PitchBox) -> Self {
        BboxPitch {
            x_bottom_left: b.bottom_left.x_m,
            y_bottom_left: b.bottom_left.y_m,
            x_bottom_right: b.bottom_right.x_m,
            y_bottom_right: b.bottom_right.y_m,
            x_bottom_middle: b.bottom_middle.x_m,
            y_bottom_middle: b.bottom_middle.y_m,
        }
    }

    pub fn to_pitch_box(&self) -> PitchBox {
        PitchBox {
            bottom_left: PitchPoint::new(self.x_bottom_left, self.y_bottom_left),
            bottom_middle: PitchPoint::new(self.x_bottom_middle, self.y_bottom_middle),
            bottom_right: PitchPoint::new(self.x_bottom_right, self.y_bottom_right),
        }
    }

    pub fn is_finite(&self) -> bool {
        [
            self.x_bottom_left,
            self.y_bottom_left,
            self.x_bottom_right,
            self.y_bottom_right,
            self.x_bottom_middle,
            self.y_bottom_middle,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// `attributes`: all three keys must be present (the official evaluator reads each one);
/// team and jersey may be null.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordAttributes {
    pub role: Role,
    #[serde(deserialize_with = "required_nullable")]
    pub team: Option<Team>,
    #[serde(deserialize_with = "required_nullable")]
    pub jersey: Option<JerseyNumber>,
}

/// An `Option` field whose key must be present (serde treats a missing `Option` as `None`
/// unless the field has its own deserialiser).
fn required_nullable<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<T>::deserialize(d)
}

/// A normalised image point of a pitch-line annotation (x, y in [0, 1] of width, height).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NormalizedPoint {
    pub x: f64,
    pub y: f64,
}

/// A JSON scalar kept as read: annotation ids (strings in the dataset) and `category_id`
/// (which the evaluator requires but never reads, so any scalar is accepted).
#[derive(Debug, Clone, PartialEq)]
pub enum JsonScalar {
    Text(String),
    Integer(i64),
    Float(f64),
    Bool(bool),
    Null,
}

impl From<u32> for JsonScalar {
    fn from(v: u32) -> Self {
        JsonScalar::Integer(v.into())
    }
}

impl From<String> for JsonScalar {
    fn from(v: String) -> Self {
        JsonScalar::Text(v)
    }
}

impl Serialize for JsonScalar {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            JsonScalar::Text(t) => s.serialize_str(t),
            JsonScalar::Integer(i) => s.serialize_i64(*i),
            JsonScalar::Float(f) => s.serialize_f64(*f),
            JsonScalar::Bool(b) => s.serialize_bool(*b),
            JsonScalar::Null => s.serialize_unit(),
        }
    }
}

impl<'de> Deserialize<'de> for JsonScalar {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = JsonScalar;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a string, a number, a boolean or null")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<JsonScalar, E> {
                Ok(JsonScalar::Text(v.to_string()))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<JsonScalar, E> {
                Ok(JsonScalar::Integer(v))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<JsonScalar, E> {
                Ok(i64::try_from(v).map_or(JsonScalar::Float(v as f64), JsonScalar::Integer))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<JsonScalar, E> {
                Ok(JsonScalar::Float(v))
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<JsonScalar, E> {
                Ok(JsonScalar::Bool(v))
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<JsonScalar, E> {
                Ok(JsonScalar::Null)
            }
        }
        d.deserialize_any(V)
    }
}

/// One person (or ball) annotation or prediction: supercategory "object".
///
/// `attributes` keys are required with explicit nulls, as the official evaluator requires;
/// `bbox_pitch` may be null (the evaluator needs it on scored frames in pitch space).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PersonRecord {
    /// Annotation id (a string in the dataset; any JSON value is kept as read).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<JsonScalar>,
    pub image_id: String,
    pub track_id: u64,
    pub supercategory: String,
    /// Required by the evaluator, never read by it; kept as read.
    pub category_id: JsonScalar,
    pub attributes: RecordAttributes,
    #[serde(default)]
    pub bbox_image: Option<BboxImage>,
    #[serde(default)]
    pub bbox_pitch: Option<BboxPitch>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confidence: Option<f64>,
}

/// The prediction records of a clip's game state: one per athlete observation that has a pitch
/// position (the official format requires `bbox_pitch`), with image ids for `split` and
/// sequence number `sequence`.
pub fn game_state_records(
    state: &crate::state::GameState,
    split: super::Split,
    sequence: u32,
) -> Vec<PersonRecord> {
    state
        .frames
        .iter()
        .flat_map(|f| {
            let image_id = super::ImageId::new(split, sequence, f.frame).to_string();
            f.athletes
                .iter()
                .filter(|a| a.pitch.is_some())
                .map(move |a| PersonRecord::from_athlete(&image_id, a))
        })
        .collect()
}

/// The game state of a set of records (ground truth or predictions); records whose image id is
/// not a 10-digit id are left out. Frames come out in increasing order.
pub fn records_game_state(records: &[PersonRecord]) -> crate::state::GameState {
    crate::state::GameState::from_observations(
        records.iter().filter_map(|r| {
            super::ImageId::parse(&r.image_id).map(|id| (id.frame, r.to_athlete()))
        }),
    )
}

impl PersonRecord {
    /// The record of an athlete seen in image `image_id`.
    pub fn from_athlete(image_id: &str, a: &AthleteState) -> Self {
        PersonRecord {
            id: None,
            image_id: image_id.to_string(),
            track_id: a.track_id,
            supercategory: "object".to_string(),
            category_id: JsonScalar::from(a.attributes.role.category_id()),
            attributes: RecordAttributes {
                role: a.attributes.role,
                team: a.attributes.team,
                jersey: a.attributes.jersey,
            },
            bbox_image: a.image_box.as_ref().map(BboxImage::from_box),
            bbox_pitch: a.pitch.as_ref().map(BboxPitch::from_pitch_box),
            confidence: a.confidence,
        }
    }

    /// The typed athlete state of this record.
    pub fn to_athlete(&self) -> AthleteState {
        AthleteState {
            track_id: self.track_id,
            attributes: Attributes::new(
                self.attributes.role,
                self.attributes.team,
                self.attributes.jersey,
            ),
            pitch: self.bbox_pitch.map(|b| b.to_pitch_box()),
            image_box: self.bbox_image.map(|b| b.to_box()),
            confidence: self.confidence,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::Split;
    use crate::geom::PitchPoint;
    use crate::state::{FrameState, GameState};

    #[test]
    fn game_state_and_records_convert_both_ways() {
        let athlete = |track_id, x| AthleteState {
            track_id,
            attributes: Attributes::new(Role::Goalkeeper, Some(Team::Right), None),
            pitch: Some(PitchBox::at(PitchPoint::new(x, -3.0))),
            image_box: Some(ImageBox::new(100.0, 200.0, 20.0, 60.0)),
            confidence: Some(0.5),
        };
        let gs = GameState {
            frames: vec![
                FrameState {
                    frame: 1,
                    athletes: vec![athlete(1, 0.5), athlete(2, 7.0)],
                },
                FrameState {
                    frame: 7,
                    athletes: vec![athlete(1, 1.5)],
                },
            ],
        };
        let recs = game_state_records(&gs, Split::Test, 42);
        assert_eq!(recs.len(), 3);
        assert_eq!(recs[2].image_id, "3042000007");
        assert_eq!(recs[0].category_id, JsonScalar::Integer(2));
        assert_eq!(records_game_state(&recs), gs);
        // Athletes without a pitch position have no place in the official format.
        let mut unplaced = gs.clone();
        unplaced.frames[0].athletes[0].pitch = None;
        assert_eq!(game_state_records(&unplaced, Split::Test, 42).len(), 2);
    }
}
