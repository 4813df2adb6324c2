//! Identification over a clip: what each detection shows (kit colours, a read number), taken
//! while its frame is decoded for detection, then gathered per track and turned into team,
//! role and jersey by [`crate::identify`].

use image::RgbImage;

use crate::detect::{AthleteDetection, DetectParams};
use crate::field::{GrassModel, OverlayMask};
use crate::geom::ImageBox;
use crate::identify::colour::{KitSample, KitSampler};
use crate::identify::jersey::{read_number, torso_occluded, DigitTemplates, JerseyRead};
use crate::identify::{identify_still, identify_tracklets, IdentifyParams, TrackletEvidence};
use crate::state::{Attributes, Role, Track};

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
    overlay: Option<OverlayMask>,
}

impl Observer {
    /// Without a grass model no kit colours are taken (numbers are still read).
    pub fn new(grass: Option<&GrassModel>, params: &IdentifyParams) -> Observer {
        Observer {
            sampler: grass.map(|g| KitSampler::new(g, params.kit.clone())),
            templates: DigitTemplates::new(&params.jersey),
            params: params.clone(),
            overlay: None,
        }
    }

    /// This observer taking no evidence from boxes that the clip's broadcast graphics cover
    /// by more than [`IdentifyParams::max_overlay_share`]: under a score bug a box shows the
    /// graphic's colours (and maybe its digits), not the athlete's kit.
    pub fn with_overlay(mut self, overlay: Option<&OverlayMask>) -> Observer {
        self.overlay = overlay.cloned();
        self
    }

    /// The evidence of each box of one frame, in order. A box whose torso is hidden by a box
    /// in front of it is not read (its number would be the front athlete's); a box cut by the
    /// image's top edge, or under the clip's broadcast graphics, gives no evidence at all.
    pub fn observe(&self, img: &RgbImage, boxes: &[ImageBox]) -> Vec<DetectionEvidence> {
        self.observe_using(self.sampler.as_ref(), img, boxes)
    }

    /// [`Observer::observe`] for a frame of its own (an independent still), whose kit colours
    /// are taken against the frame's own grass model.
    pub fn observe_with_grass(
        &self,
        img: &RgbImage,
        boxes: &[ImageBox],
        grass: &GrassModel,
    ) -> Vec<DetectionEvidence> {
        let sampler = KitSampler::new(grass, self.params.kit.clone());
        self.observe_using(Some(&sampler), img, boxes)
    }

    fn observe_using(
        &self,
        sampler: Option<&KitSampler>,
        img: &RgbImage,
        boxes: &[ImageBox],
    ) -> Vec<DetectionEvidence> {
        boxes
            .iter()
            .map(|b| {
                let under_graphics = self.overlay.as_ref().is_some_and(|m| {
                    m.covered_share(b, img.width(), img.height()) > self.params.max_overlay_share
                });
                // A box cut by the image's top edge shows legs where the shirt rows should be.
                let cut_at_top = b.y_px < 1.0;
                if under_graphics || cut_at_top {
                    return DetectionEvidence::default();
                }
                // `torso_occluded` skips the box itself among all the frame's boxes.
                let hidden = torso_occluded(b, boxes, &self.params.jersey);
                DetectionEvidence {
                    kit: sampler.and_then(|s| s.sample(img, b)),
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
/// (`roles`, when given, fixes each track's role). A clip of one frame is identified as a still
/// ([`identify_frame`]'s rules). Returns the attributes given, in track order.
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
    // A clip of one frame is a still: no tracklet has more than one look.
    let attrs = if evidence.len() == 1 && roles.is_none() {
        let mut attrs = identify_still(&gathered, params);
        for (a, e) in attrs.iter_mut().zip(&gathered) {
            a.jersey = still_number(a, e.reads.first(), params);
        }
        attrs
    } else {
        identify_tracklets(&gathered, roles, params)
    };
    for (t, a) in tracks.iter_mut().zip(&attrs) {
        t.track.attributes = *a;
    }
    attrs
}

/// The attributes of each detection of one frame read on its own, as for a single still (no
/// tracks, no vote over time): a detection beyond the lines by the detector's own rule
/// ([`AthleteDetection::is_beyond_lines`], role `other` in `gsr detect`'s files) is other and
/// left out of the rest; the others' roles and teams come from [`identify_still`] (teams split
/// from the frame's kits, at most one keeper per side, one main referee, assistants on the
/// touchlines), and a number is kept when its one read reaches
/// [`JerseyParams::still_min_confidence`](crate::identify::jersey::JerseyParams). `evidence`
/// is in detection order (missing entries: nothing observed).
pub fn identify_frame(
    detections: &[AthleteDetection],
    evidence: &[DetectionEvidence],
    detect: &DetectParams,
    params: &IdentifyParams,
) -> Vec<Attributes> {
    let kept: Vec<usize> = (0..detections.len())
        .filter(|&i| !detections[i].is_beyond_lines(detect))
        .collect();
    let gathered: Vec<TrackletEvidence> = kept
        .iter()
        .map(|&i| {
            let d = &detections[i];
            let b = &d.image_box;
            let ev = evidence.get(i).copied().unwrap_or_default();
            TrackletEvidence {
                kits: ev.kit.into_iter().collect(),
                places: d.pitch.iter().map(|p| (1, [p.x_m, p.y_m])).collect(),
                image_x: vec![(1, b.x_px + 0.5 * b.w_px)],
                reads: Vec::new(),
                observations: 1,
            }
        })
        .collect();
    let mut attrs = vec![Attributes::new(Role::Other, None, None); detections.len()];
    for (&i, mut a) in kept.iter().zip(identify_still(&gathered, params)) {
        a.jersey = still_number(&a, evidence.get(i).and_then(|e| e.read).as_ref(), params);
        attrs[i] = a;
    }
    attrs
}

/// The number of a player seen once: his one read, when confident enough.
fn still_number(
    a: &Attributes,
    read: Option<&JerseyRead>,
    params: &IdentifyParams,
) -> Option<crate::state::JerseyNumber> {
    read.filter(|r| a.role == Role::Player && r.confidence >= params.jersey.still_min_confidence)
        .map(|r| r.number)
}
