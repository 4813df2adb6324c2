//! Identification over a clip: what each detection shows (kit colours, a read number), taken
//! while its frame is decoded for detection, then gathered per track and turned into team,
//! role and jersey by [`crate::identify`].

use image::RgbImage;

use crate::field::GrassModel;
use crate::geom::ImageBox;
use crate::identify::colour::{KitSample, KitSampler};
use crate::identify::jersey::{read_number, torso_occluded, DigitTemplates, JerseyRead};
use crate::identify::{identify_tracklets, IdentifyParams, TrackletEvidence};
use crate::state::{Attributes, Track};

/// What one detection showed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DetectionEvidence {
    pub kit: Option<KitSample>,
    pub read: Option<JerseyRead>,
}

/// Per-clip state of the per-detection observation: the kit sampler (needs the clip's grass
/// model) and the digit templates.
pub struct Observer {
    sampler: Option<KitSampler>,
    templates: DigitTemplates,
    params: IdentifyParams,
}

impl Observer {
    /// Without a grass model no kit colours are taken (numbers are still read).
    pub fn new(grass: Option<&GrassModel>, params: &IdentifyParams) -> Observer {
        Observer {
            sampler: grass.map(|g| KitSampler::new(g, params.kit.clone())),
            templates: DigitTemplates::new(&params.jersey),
            params: params.clone(),
        }
    }

    /// The evidence of each box of one frame, in order. A box whose torso is hidden by a box
    /// in front of it is not read (its number would be the front athlete's).
    pub fn observe(&self, img: &RgbImage, boxes: &[ImageBox]) -> Vec<DetectionEvidence> {
        boxes
            .iter()
            .map(|b| {
                // `torso_occluded` skips the box itself among all the frame's boxes.
                let hidden = torso_occluded(b, boxes, &self.params.jersey);
                DetectionEvidence {
                    kit: self.sampler.as_ref().and_then(|s| s.sample(img, b)),
                    read: (!hidden)
                        .then(|| read_number(img, b, &self.templates, &self.params.jersey))
                        .flatten(),
                }
            })
            .collect()
    }

    pub fn params(&self) -> &IdentifyParams {
        &self.params
    }
}

/// A track with, per point, the index of the detection it came from in that frame's
/// detections (None for interpolated points).
#[derive(Debug, Clone)]
pub struct SourcedTrack {
    pub track: Track,
    pub sources: Vec<Option<usize>>,
}

/// Gathers each track's evidence (`evidence[frame - 1][detection]`) and sets its attributes
/// (`roles`, when given, fixes each track's role). Returns the attributes given, in track order.
pub fn identify_tracks(
    tracks: &mut [SourcedTrack],
    evidence: &[Vec<DetectionEvidence>],
    roles: Option<&[crate::state::Role]>,
    params: &IdentifyParams,
) -> Vec<Attributes> {
    let gathered: Vec<TrackletEvidence> = tracks
        .iter()
        .map(|t| {
            let mut e = TrackletEvidence::default();
            for (pt, src) in t.track.points.iter().zip(&t.sources) {
                if let Some(b) = &pt.image_box {
                    e.image_x.push((pt.frame, b.x_px + 0.5 * b.w_px));
                }
                if let Some(p) = &pt.pitch {
                    e.places
                        .push((pt.frame, [p.bottom_middle.x_m, p.bottom_middle.y_m]));
                }
                let Some(d) = src.and_then(|d| {
                    evidence
                        .get((pt.frame as usize).checked_sub(1)?)
                        .and_then(|f| f.get(d))
                }) else {
                    continue;
                };
                e.observations += 1;
                if let Some(k) = d.kit {
                    e.kits.push(k);
                }
                if let Some(r) = d.read {
                    e.reads.push(r);
                }
            }
            e
        })
        .collect();
    let attrs = identify_tracklets(&gathered, roles, params);
    for (t, a) in tracks.iter_mut().zip(&attrs) {
        t.track.attributes = *a;
    }
    attrs
}
