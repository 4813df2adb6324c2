use gsr::calib::fit::score_camera;
use gsr::calib::{fit_camera, FitParams, Model, Observation};
use gsr::dataset::read_line_annotations;
use gsr::eval::calibration::{image_accuracy, projected_polylines, scale_points};
use gsr::pitch::PitchClass;
fn main() {
    let dir = std::env::args().nth(1).unwrap();
    let n: usize = std::env::args().nth(2).unwrap().parse().unwrap();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let model = Model::new();
    let p = FitParams {
        distinct_classes: true,
        ..FitParams::default()
    };
    for f in files.iter().take(n) {
        let lines = read_line_annotations(f).unwrap();
        let px = scale_points(&lines, 960, 540);
        let lab: Vec<Observation> = px
            .iter()
            .filter_map(|(k, v)| {
                Some(Observation {
                    points: v.clone(),
                    class: Some(k.parse::<PitchClass>().ok()?),
                })
            })
            .collect();
        let unl: Vec<Observation> = lab
            .iter()
            .map(|o| Observation {
                points: o.points.clone(),
                class: None,
            })
            .collect();
        let fl = fit_camera(&model, &lab, 960, 540, &p).unwrap();
        let fu = fit_camera(&model, &unl, 960, 540, &p).unwrap();
        let acc_l = image_accuracy(
            &projected_polylines(&fl.params.to_camera(), 960, 540, 0.9),
            &px,
            5.0,
        );
        let acc_u = image_accuracy(
            &projected_polylines(&fu.params.to_camera(), 960, 540, 0.9),
            &px,
            5.0,
        );
        let (sl, _) = score_camera(&model, &unl, 960, 540, &fl.params, &p);
        let names: Vec<String> = lab
            .iter()
            .map(|o| format!("{}:{}", o.class.unwrap().name(), o.points.len()))
            .collect();
        let got: Vec<String> = fu
            .classes
            .iter()
            .map(|c| c.map(|c| c.name().to_string()).unwrap_or("-".into()))
            .collect();
        if acc_u < acc_l {
            println!(
                "{} acc L {:.2} U {:.2} | score(truth) {:.3} score(found) {:.3}\n   {:?}\n   {:?}",
                f.display(),
                acc_l,
                acc_u,
                sl,
                fu.score,
                names,
                got
            );
        }
    }
}
