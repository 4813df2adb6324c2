//! Tuning aid: prints pixels of a frame with their HSV and the clip grass model's verdict.
//!
//!     cargo run --release --example px_probe -- IMAGE X0 Y X1
use gsr::field::{rgb_to_hsv, GrassModel, GrassParams};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = gsr::dataset::read_frame(std::path::Path::new(&a[1])).unwrap();
    let (x0, y, x1): (u32, u32, u32) = (
        a[2].parse().unwrap(),
        a[3].parse().unwrap(),
        a[4].parse().unwrap(),
    );
    let g = GrassModel::fit(&[&img], &GrassParams::default()).unwrap();
    println!("{g:?}");
    for x in (x0..x1).step_by(2) {
        let p = img.get_pixel(x, y).0;
        let (h, s, v) = rgb_to_hsv(p);
        println!(
            "{x},{y} {p:?} h {h:.0} s {s:.2} v {v:.2} grass {}",
            g.is_grass(p)
        );
    }
}
