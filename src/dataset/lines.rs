//! SoccerNet camera-calibration line annotations: `{class name: [{"x": .., "y": ..}, ...]}` with
//! x, y normalised to [0, 1] of the image (sn-calibration's format, also used by the WorldCup
//! 2014 test annotations).

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use super::json::read_bytes;
use super::DatasetError;

/// Points per class name, normalised image coordinates, in file order.
pub type LineAnnotations = BTreeMap<String, Vec<[f64; 2]>>;

/// Reads one line-annotation file. Class names are kept as written (including names outside
/// the 26 classes such as "Line unknown"); coordinates must be finite numbers.
pub fn read_line_annotations(file: &Path) -> Result<LineAnnotations, DatasetError> {
    let bytes = read_bytes(file)?;
    let doc: Value = serde_json::from_slice(&bytes).map_err(|e| DatasetError::Json {
        file: file.to_path_buf(),
        path: ".".into(),
        message: e.to_string(),
    })?;
    let Value::Object(map) = doc else {
        return Err(DatasetError::invalid(
            file,
            ".",
            "expected an object of classes",
        ));
    };
    let mut out = LineAnnotations::new();
    for (name, pts) in map {
        let Value::Array(arr) = pts else {
            return Err(DatasetError::invalid(
                file,
                format!("{name:?}"),
                "expected an array of points",
            ));
        };
        let mut v = Vec::with_capacity(arr.len());
        for (i, p) in arr.iter().enumerate() {
            let coord = |key: &str| -> Result<f64, DatasetError> {
                p.get(key)
                    .and_then(Value::as_f64)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        DatasetError::invalid(
                            file,
                            format!("{name:?}[{i}].{key}"),
                            "expected a finite number",
                        )
                    })
            };
            v.push([coord("x")?, coord("y")?]);
        }
        out.insert(name, v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_points_and_names_bad_fields() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("a.json");
        std::fs::write(&good, r#"{"Side line top": [{"x": 0.1, "y": 0.2}, {"x": 0.5, "y": 0.25}], "Line unknown": []}"#).unwrap();
        let l = read_line_annotations(&good).unwrap();
        assert_eq!(l["Side line top"], vec![[0.1, 0.2], [0.5, 0.25]]);
        assert!(l["Line unknown"].is_empty());
        let bad = dir.path().join("b.json");
        std::fs::write(&bad, r#"{"Side line top": [{"x": 0.1}]}"#).unwrap();
        let e = read_line_annotations(&bad).unwrap_err().to_string();
        assert!(
            e.contains("b.json") && e.contains("\"Side line top\"[0].y"),
            "{e}"
        );
        std::fs::write(&bad, "[1]").unwrap();
        assert!(read_line_annotations(&bad).is_err());
    }
}
