//! Reader/writer round trips: what the writers write, the readers read back unchanged.

use std::collections::BTreeMap;

use gsr::dataset::{
    read_labels, read_predictions, write_labels, write_predictions, CameraAnnotation, JsonScalar,
    NormalizedPoint, PersonRecord, PitchAnnotation, RecordAttributes,
};
use gsr::geom::Camera;
use gsr::pitch::PitchClass;
use gsr::state::{JerseyNumber, Role, Team};
use gsr::synth::eval_cases::{benchmark_case, generate_case, EvalCaseParams};
use proptest::prelude::*;

#[test]
fn labels_round_trip_with_pitch_and_camera_annotations() {
    let dir = tempfile::tempdir().unwrap();
    let mut labels = benchmark_case(5, 8, 6, 1).sequences.remove(0).labels;
    let image_id = labels.images[0].image_id.clone();
    let mut lines = BTreeMap::new();
    lines.insert(
        PitchClass::GoalLeftPostLeft,
        vec![
            NormalizedPoint { x: 0.1, y: 0.2 },
            NormalizedPoint { x: 0.1, y: 0.35 },
        ],
    );
    lines.insert(
        PitchClass::CircleCentral,
        vec![NormalizedPoint { x: 0.5, y: 0.5 }],
    );
    labels.pitches.push(PitchAnnotation {
        id: Some(JsonScalar::from("p1".to_string())),
        image_id: image_id.clone(),
        category_id: JsonScalar::from(5u32),
        lines,
        other_lines: BTreeMap::from([(
            "Line unknown".to_string(),
            vec![NormalizedPoint { x: 0.7, y: 0.9 }],
        )]),
    });
    let mut cam = Camera::with_angles(3.0, 72.0, 0.5, 1800.0, [960.0, 540.0], [0.5, 57.0, -17.0]);
    cam.radial_distortion[0] = -0.02;
    labels.cameras.push(CameraAnnotation {
        id: Some(JsonScalar::from("c1".to_string())),
        image_id,
        category_id: JsonScalar::Float(6.0),
        parameters: cam,
    });
    let file = dir.path().join("Labels-GameState.json");
    write_labels(&file, &labels).unwrap();
    let back = read_labels(&file).unwrap();
    assert_eq!(back, labels);
    // The class name with its trailing space is written as the dataset spells it.
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"Goal left post left \""));
}

#[test]
fn generated_ground_truth_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    for index in 0..20 {
        let case = generate_case(9, index, &EvalCaseParams::default());
        for s in &case.sequences {
            let file = dir.path().join(format!("{index}-{}.json", s.name));
            write_labels(&file, &s.labels).unwrap();
            assert_eq!(read_labels(&file).unwrap(), s.labels);
        }
    }
}

fn arb_record() -> impl Strategy<Value = PersonRecord> {
    (
        (1u32..=4, 1u32..=999, 1u32..=750),
        0u64..100_000,
        prop::sample::select(vec![
            Role::Player,
            Role::Goalkeeper,
            Role::Referee,
            Role::Other,
            Role::Ball,
        ]),
        prop::option::of(prop::bool::ANY),
        prop::option::of(0u16..=10000),
        (-60.0..60.0f64, -40.0..40.0f64, 0.0..2.0f64),
        prop::option::of((
            -100.0..2000.0f64,
            -100.0..1200.0f64,
            0.0..300.0f64,
            0.0..500.0f64,
        )),
        prop::option::of(0.0..1.0f64),
    )
        .prop_map(
            |((split, seq, frame), track_id, role, team, jersey, (x, y, w), bbox, conf)| {
                PersonRecord {
                    id: None,
                    image_id: format!("{split}{seq:03}{frame:06}"),
                    track_id,
                    supercategory: "object".into(),
                    category_id: JsonScalar::from(role.category_id()),
                    attributes: RecordAttributes {
                        role,
                        team: team.map(|l| if l { Team::Left } else { Team::Right }),
                        jersey: jersey.map(|j| JerseyNumber::new(j).unwrap()),
                    },
                    bbox_image: bbox.map(|(bx, by, bw, bh)| {
                        gsr::dataset::BboxImage::from_box(&gsr::geom::ImageBox::new(bx, by, bw, bh))
                    }),
                    bbox_pitch: Some(gsr::dataset::BboxPitch {
                        x_bottom_left: x - w,
                        y_bottom_left: y,
                        x_bottom_right: x + w,
                        y_bottom_right: y,
                        x_bottom_middle: x,
                        y_bottom_middle: y,
                    }),
                    confidence: conf,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn predictions_round_trip_losslessly(records in prop::collection::vec(arb_record(), 0..40)) {
        // Track ids must be unique per image for the writer: keep the first of each.
        let mut seen = std::collections::HashSet::new();
        let records: Vec<PersonRecord> = records
            .into_iter()
            .filter(|r| seen.insert((r.image_id.clone(), r.track_id)))
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("SNGS-001.json");
        write_predictions(&file, &records).unwrap();
        let back = read_predictions(&file).unwrap();
        prop_assert_eq!(back.records, records);
        prop_assert_eq!(back.skipped_non_object, 0);
    }
}

#[test]
fn writer_refuses_what_the_evaluator_would_reject() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.json");
    let base = benchmark_case(2, 2, 2, 1).sequences.remove(0).predictions;
    let mut dup = base.clone();
    dup.push(base[0].clone());
    let e = write_predictions(&file, &dup).unwrap_err().to_string();
    assert!(e.contains("appears twice"), "{e}");
    let mut bad_id = base.clone();
    bad_id[0].image_id = "12".into();
    assert!(write_predictions(&file, &bad_id)
        .unwrap_err()
        .to_string()
        .contains("10-digit"));
    let mut no_pitch = base.clone();
    no_pitch[1].bbox_pitch = None;
    assert!(write_predictions(&file, &no_pitch)
        .unwrap_err()
        .to_string()
        .contains("bbox_pitch"));
    assert!(!file.exists(), "nothing written on refusal");
}

#[test]
fn other_supercategories_in_predictions_are_skipped_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.json");
    let recs = benchmark_case(3, 2, 2, 1).sequences.remove(0).predictions;
    let mut v = serde_json::json!({ "predictions": recs });
    v["predictions"].as_array_mut().unwrap().push(
        serde_json::json!({"supercategory": "camera", "image_id": "2001000001", "parameters": {}}),
    );
    std::fs::write(&file, serde_json::to_vec(&v).unwrap()).unwrap();
    let back = read_predictions(&file).unwrap();
    assert_eq!(back.records.len(), recs.len());
    assert_eq!(back.skipped_non_object, 1);
}
