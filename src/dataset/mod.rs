//! SoccerNet-GSR data: the `Labels-GameState.json` ground truth, the official prediction files,
//! dataset roots (`SoccerNetGS/<split>/SNGS-XXX`) and image ids (DESIGN.md section 4); also the
//! per-image detection files of `gsr detect` and YOLO label files ([`read_detection_file`],
//! [`read_yolo_labels`]).
//!
//! Readers are strict and name the file and JSON path of anything malformed; writers are atomic
//! (temp file + rename).

mod detections;
mod error;
mod frames;
mod image_id;
mod json;
mod labels;
mod lines;
mod mot;
mod predictions;
mod records;
mod root;

pub use detections::{
    read_detection_file, read_yolo_labels, write_detection_file, DetectionFile, DetectionRecord,
    PitchXY, YoloBox, LABEL_SIDE_MARGIN_RATIO, LABEL_TOP_MARGIN_RATIO,
};
pub use error::DatasetError;
pub use frames::{list_frames, read_frame, FRAME_EXTENSIONS};
pub use image_id::{legacy_frame_index, sequence_number, ImageId, Split};
pub use json::write_atomic;
pub use labels::{
    frame_order_key, read_labels, write_labels, CameraAnnotation, Category, ImageInfo, Labels,
    PitchAnnotation, SequenceInfo,
};
pub use lines::{read_line_annotations, LineAnnotations};
pub use mot::{
    is_mot_sequence, mot_identified_predictions, mot_image_id, mot_predictions, mot_rows,
    mot_sequence_with, parse_gameinfo, parse_tracklet_class, read_gameinfo, read_mot_rows,
    read_mot_sequence, read_seqinfo, rekey_to_mot_frames, write_mot, MotIdentity, MotRow,
    MotSequence, SeqInfo, GAMEINFO_FILE, MOT_GT_FILE, MOT_SEQUENCE_NUMBER, SEQINFO_FILE,
};
pub use predictions::{read_predictions, write_predictions, Predictions};
pub use records::{
    game_state_records, records_game_state, BboxImage, BboxPitch, JsonScalar, NormalizedPoint,
    PersonRecord, RecordAttributes,
};
pub use root::{prediction_path, sequence_dirs, SequenceDir, LABELS_FILE};
