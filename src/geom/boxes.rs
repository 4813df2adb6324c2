//! Axis-aligned boxes in image pixels.

use super::ImagePoint;

/// An axis-aligned box in pixels: top-left corner and size (the dataset's `bbox_image`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageBox {
    pub x_px: f64,
    pub y_px: f64,
    pub w_px: f64,
    pub h_px: f64,
}

impl ImageBox {
    pub fn new(x_px: f64, y_px: f64, w_px: f64, h_px: f64) -> Self {
        ImageBox {
            x_px,
            y_px,
            w_px,
            h_px,
        }
    }

    /// Box area in square pixels (zero for degenerate or negative sizes).
    pub fn area_px2(&self) -> f64 {
        self.w_px.max(0.0) * self.h_px.max(0.0)
    }

    pub fn center(&self) -> ImagePoint {
        ImagePoint::new(self.x_px + self.w_px / 2.0, self.y_px + self.h_px / 2.0)
    }

    /// The middle of the bottom edge: where the feet are.
    pub fn bottom_middle(&self) -> ImagePoint {
        ImagePoint::new(self.x_px + self.w_px / 2.0, self.y_px + self.h_px)
    }

    pub fn bottom_left(&self) -> ImagePoint {
        ImagePoint::new(self.x_px, self.y_px + self.h_px)
    }

    pub fn bottom_right(&self) -> ImagePoint {
        ImagePoint::new(self.x_px + self.w_px, self.y_px + self.h_px)
    }

    /// Area shared with `other`, square pixels (0 when they do not overlap).
    pub fn intersection_px2(&self, other: &ImageBox) -> f64 {
        let iw = ((self.x_px + self.w_px).min(other.x_px + other.w_px) - self.x_px.max(other.x_px))
            .max(0.0);
        let ih = ((self.y_px + self.h_px).min(other.y_px + other.h_px) - self.y_px.max(other.y_px))
            .max(0.0);
        iw * ih
    }

    /// Intersection over union in [0, 1]; 0 when either box is empty.
    ///
    /// Computed as the official evaluator does (TrackEval `_calculate_box_ious`, xywh): boxes
    /// with an area <= machine epsilon, or a union <= epsilon, give 0.
    pub fn iou(&self, other: &ImageBox) -> f64 {
        let (ax0, ay0) = (self.x_px, self.y_px);
        let (ax1, ay1) = (self.x_px + self.w_px, self.y_px + self.h_px);
        let (bx0, by0) = (other.x_px, other.y_px);
        let (bx1, by1) = (other.x_px + other.w_px, other.y_px + other.h_px);
        let inter = self.intersection_px2(other);
        let area_a = (ax1 - ax0) * (ay1 - ay0);
        let area_b = (bx1 - bx0) * (by1 - by0);
        let union = area_a + area_b - inter;
        if area_a <= f64::EPSILON || area_b <= f64::EPSILON || union <= f64::EPSILON {
            return 0.0;
        }
        inter / union
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn iou_of_known_boxes() {
        let a = ImageBox::new(0.0, 0.0, 10.0, 10.0);
        let b = ImageBox::new(5.0, 0.0, 10.0, 10.0);
        assert!((a.iou(&b) - 50.0 / 150.0).abs() < 1e-12);
        assert_eq!(a.iou(&a), 1.0);
        assert_eq!(a.iou(&ImageBox::new(20.0, 20.0, 5.0, 5.0)), 0.0);
        assert_eq!(a.iou(&ImageBox::new(1.0, 1.0, 0.0, 5.0)), 0.0);
    }

    fn arb_box() -> impl Strategy<Value = ImageBox> {
        (
            -100.0..100.0f64,
            -100.0..100.0f64,
            0.0..80.0f64,
            0.0..80.0f64,
        )
            .prop_map(|(x, y, w, h)| ImageBox::new(x, y, w, h))
    }

    proptest! {
        #[test]
        fn iou_is_symmetric_and_in_unit_interval(a in arb_box(), b in arb_box()) {
            let ab = a.iou(&b);
            let ba = b.iou(&a);
            prop_assert!((0.0..=1.0).contains(&ab));
            prop_assert!((ab - ba).abs() < 1e-12);
        }

        #[test]
        fn iou_with_itself_is_one_when_not_empty(a in arb_box()) {
            prop_assume!(a.area_px2() > 1e-6);
            prop_assert!((a.iou(&a) - 1.0).abs() < 1e-12);
        }
    }
}
