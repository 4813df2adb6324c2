use gsr::field::{analyse_frame, FieldParams, GrassModel, GrassParams};
fn main() {
    let dir = std::env::args().nth(1).unwrap();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let n = files.len();
    let picks: Vec<usize> = (0..9).map(|i| i * (n - 1) / 8).collect();
    let imgs: Vec<_> = picks
        .iter()
        .map(|&i| image::open(&files[i]).unwrap().to_rgb8())
        .collect();
    let refs: Vec<_> = imgs.iter().collect();
    let clip = GrassModel::fit(&refs, &GrassParams::default()).unwrap();
    println!("clip {:?}", clip);
    for &i in &[0usize, 9, 30, 100, 300] {
        let img = image::open(&files[i]).unwrap().to_rgb8();
        let own = GrassModel::fit(&[&img], &GrassParams::default()).unwrap();
        let a = analyse_frame(&img, &clip, &FieldParams::default());
        let b = analyse_frame(&img, &own, &FieldParams::default());
        println!("frame {i}: own {:?}\n   clip-model groups {} field {:.2} | own-model groups {} field {:.2}", own, a.groups.len(), a.field_fraction, b.groups.len(), b.field_fraction);
    }
}
