//! Camera calibration: the pitch model as the solver sees it ([`model`]), the solver's camera
//! ([`view`]), a small robust Levenberg-Marquardt ([`lm`]) and the fit of a camera to marking
//! observations, labelled or not ([`fit`]), and the calibration of frames and clips ([`frame`]).

pub mod aspect;
pub mod fit;
pub mod frame;
pub mod hypotheses;
pub mod lm;
pub mod model;
pub mod view;

pub use fit::{
    fit_camera, fit_camera_best_labelling, named_observations, refine_camera, Fit, FitParams,
    FreeParams, Model, Observation,
};
pub use frame::{
    calibrate_clip, calibrate_evidence, calibrate_image, CalibParams, ClipParams, FrameCalib,
    FrameEvidence, FrameStatus, RmsTier, ValidityParams,
};
pub use view::{CameraParams, View};
