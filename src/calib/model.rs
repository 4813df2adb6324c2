//! The pitch model as the calibration stage sees it: each of the 26 classes as a ground segment,
//! a ground arc, or a raised segment (goal posts and crossbars), with closest-point queries.

use std::f64::consts::PI;

use nalgebra::Vector3;

use crate::pitch::{ClassGeometry, PitchClass};

/// One class's geometry in the form the solver queries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Element {
    /// A segment on the ground, pitch metres.
    Ground { a: [f64; 2], b: [f64; 2] },
    /// A circular arc on the ground: centre, radius, the unit direction of its middle, the
    /// cosine of its half span, whether it is the full circle, and its two ends (clockwise,
    /// counter-clockwise of the middle).
    Arc {
        c: [f64; 2],
        r: f64,
        mid: [f64; 2],
        cos_half: f64,
        full: bool,
        ends: [[f64; 2]; 2],
    },
    /// A segment off the ground (world metres, z down).
    Raised { a: Vector3<f64>, b: Vector3<f64> },
}

impl Element {
    pub fn of(class: PitchClass) -> Element {
        match class.geometry() {
            ClassGeometry::Segment { from, to } => {
                if from.z_m == 0.0 && to.z_m == 0.0 {
                    Element::Ground {
                        a: [from.x_m, from.y_m],
                        b: [to.x_m, to.y_m],
                    }
                } else {
                    Element::Raised {
                        a: Vector3::new(from.x_m, from.y_m, from.z_m),
                        b: Vector3::new(to.x_m, to.y_m, to.z_m),
                    }
                }
            }
            ClassGeometry::Arc {
                cx_m,
                cy_m,
                radius_m,
                start_rad,
                end_rad,
            } => {
                let mid_rad = 0.5 * (start_rad + end_rad);
                let half = 0.5 * (end_rad - start_rad);
                let at = |a: f64| [cx_m + radius_m * a.cos(), cy_m + radius_m * a.sin()];
                Element::Arc {
                    c: [cx_m, cy_m],
                    r: radius_m,
                    mid: [mid_rad.cos(), mid_rad.sin()],
                    cos_half: half.cos(),
                    full: half >= PI - 1e-12,
                    ends: [at(mid_rad - half), at(mid_rad + half)],
                }
            }
        }
    }

    pub fn is_ground(&self) -> bool {
        !matches!(self, Element::Raised { .. })
    }

    /// Closest point of a ground element to the pitch point `q` (metres). `None` for raised
    /// elements.
    #[inline]
    pub fn closest_ground(&self, q: [f64; 2]) -> Option<[f64; 2]> {
        match *self {
            Element::Ground { a, b } => Some(closest_on_segment(a, b, q)),
            Element::Arc {
                c,
                r,
                mid,
                cos_half,
                full,
                ends,
            } => {
                let (dx, dy) = (q[0] - c[0], q[1] - c[1]);
                let n = (dx * dx + dy * dy).sqrt();
                if n == 0.0 {
                    return Some([c[0] + r * mid[0], c[1] + r * mid[1]]);
                }
                // On the arc when the angle from its middle is within the half span (compared
                // as cosines, no trigonometry); else the nearer end.
                let (ux, uy) = (dx / n, dy / n);
                if full || ux * mid[0] + uy * mid[1] >= cos_half {
                    return Some([c[0] + r * ux, c[1] + r * uy]);
                }
                let ccw = mid[0] * uy - mid[1] * ux >= 0.0;
                Some(ends[usize::from(ccw)])
            }
            Element::Raised { .. } => None,
        }
    }
}

/// A ground element in the form the camera search queries for every sparse point and every
/// class: the pitch's straight lines as axis-aligned spans (no division), other segments with
/// their inverse squared length kept, arcs as [`Element::Arc`]. The offsets it gives are those
/// of [`Element::closest_ground`] up to rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SearchElement {
    /// A segment along the pitch's x axis at `y`, from `x0` to `x1` (`x0 <= x1`).
    AlongX { y: f64, x0: f64, x1: f64 },
    /// A segment along the pitch's y axis at `x`, from `y0` to `y1` (`y0 <= y1`).
    AlongY { x: f64, y0: f64, y1: f64 },
    /// Any other ground segment: start, direction (end - start) and 1 / |direction|^2
    /// (0 for a point).
    Segment {
        a: [f64; 2],
        v: [f64; 2],
        inv_len2: f64,
    },
    /// A ground arc (as [`Element::Arc`]).
    Arc(Element),
    /// A raised segment: not a ground query.
    Raised,
}

impl SearchElement {
    pub fn of(e: &Element) -> SearchElement {
        match *e {
            Element::Ground { a, b } if a[1] == b[1] => SearchElement::AlongX {
                y: a[1],
                x0: a[0].min(b[0]),
                x1: a[0].max(b[0]),
            },
            Element::Ground { a, b } if a[0] == b[0] => SearchElement::AlongY {
                x: a[0],
                y0: a[1].min(b[1]),
                y1: a[1].max(b[1]),
            },
            Element::Ground { a, b } => {
                let v = [b[0] - a[0], b[1] - a[1]];
                let len2 = v[0] * v[0] + v[1] * v[1];
                SearchElement::Segment {
                    a,
                    v,
                    inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 },
                }
            }
            Element::Arc { .. } => SearchElement::Arc(*e),
            Element::Raised { .. } => SearchElement::Raised,
        }
    }

    /// Offset from the pitch point `q` to the element's closest point (metres); `None` for a
    /// raised element (and for an `Arc` made from anything but [`Element::Arc`], which
    /// [`SearchElement::of`] never makes).
    #[inline]
    pub fn offset(&self, q: [f64; 2]) -> Option<[f64; 2]> {
        match *self {
            SearchElement::AlongX { y, x0, x1 } => Some([q[0].max(x0).min(x1) - q[0], y - q[1]]),
            SearchElement::AlongY { x, y0, y1 } => Some([x - q[0], q[1].max(y0).min(y1) - q[1]]),
            SearchElement::Segment { a, v, inv_len2 } => {
                let t = (((q[0] - a[0]) * v[0] + (q[1] - a[1]) * v[1]) * inv_len2).clamp(0.0, 1.0);
                Some([a[0] + t * v[0] - q[0], a[1] + t * v[1] - q[1]])
            }
            SearchElement::Arc(Element::Arc {
                c,
                r,
                mid,
                cos_half,
                full,
                ends,
            }) => {
                let (dx, dy) = (q[0] - c[0], q[1] - c[1]);
                let n2 = dx * dx + dy * dy;
                if n2 == 0.0 {
                    return Some([c[0] + r * mid[0] - q[0], c[1] + r * mid[1] - q[1]]);
                }
                let n = n2.sqrt();
                // On the arc when the angle from its middle is within the half span; the
                // offset to the circle is (r / n - 1) (dx, dy).
                let along = dx * mid[0] + dy * mid[1];
                if full || along >= cos_half * n {
                    let s = r / n - 1.0;
                    return Some([s * dx, s * dy]);
                }
                let ccw = mid[0] * dy - mid[1] * dx >= 0.0;
                let e = ends[usize::from(ccw)];
                Some([e[0] - q[0], e[1] - q[1]])
            }
            SearchElement::Arc(_) | SearchElement::Raised => None,
        }
    }
}

/// The 26 elements, indexed like [`PitchClass::ALL`].
pub fn elements() -> [Element; 26] {
    std::array::from_fn(|i| Element::of(PitchClass::ALL[i]))
}

/// Index of a class in [`PitchClass::ALL`].
pub fn class_index(class: PitchClass) -> usize {
    PitchClass::ALL
        .iter()
        .position(|c| *c == class)
        .expect("every class is in ALL")
}

/// Closest point to `q` on the segment a-b (2-D).
#[inline]
pub fn closest_on_segment(a: [f64; 2], b: [f64; 2], q: [f64; 2]) -> [f64; 2] {
    let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = vx * vx + vy * vy;
    if len2 == 0.0 {
        return a;
    }
    let t = (((q[0] - a[0]) * vx + (q[1] - a[1]) * vy) / len2).clamp(0.0, 1.0);
    [a[0] + t * vx, a[1] + t * vy]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_points_lie_on_the_elements() {
        let side = Element::of(PitchClass::SideLineTop);
        assert_eq!(side.closest_ground([10.0, -30.0]), Some([10.0, -34.0]));
        assert_eq!(side.closest_ground([70.0, -30.0]), Some([52.5, -34.0]));
        let circle = Element::of(PitchClass::CircleCentral);
        let p = circle.closest_ground([3.0, 4.0]).unwrap();
        assert!((p[0] - 9.15 * 0.6).abs() < 1e-9 && (p[1] - 9.15 * 0.8).abs() < 1e-9);
        // The right penalty arc spans angles around pi; a point straight right of its centre
        // (inside the penalty area) snaps to an arc end.
        let arc = Element::of(PitchClass::CircleRight);
        let end = arc.closest_ground([50.0, 0.0]).unwrap();
        assert!((end[0] - 36.0).abs() < 1e-9, "{end:?}");
        let mid = arc.closest_ground([20.0, 0.0]).unwrap();
        assert!((mid[0] - (41.5 - 9.15)).abs() < 1e-9 && mid[1].abs() < 1e-9);
        assert!(Element::of(PitchClass::GoalLeftCrossbar)
            .closest_ground([0.0, 0.0])
            .is_none());
    }

    #[test]
    fn the_search_form_of_a_line_is_axis_aligned() {
        let side = SearchElement::of(&Element::of(PitchClass::SideLineTop));
        assert_eq!(
            side,
            SearchElement::AlongX {
                y: -34.0,
                x0: -52.5,
                x1: 52.5
            }
        );
        assert_eq!(side.offset([70.0, -30.0]), Some([-17.5, -4.0]));
        let diagonal = SearchElement::of(&Element::Ground {
            a: [0.0, 0.0],
            b: [4.0, 4.0],
        });
        assert!(matches!(diagonal, SearchElement::Segment { .. }));
        let o = diagonal.offset([0.0, 2.0]).unwrap();
        assert!(
            (o[0] - 1.0).abs() < 1e-12 && (o[1] + 1.0).abs() < 1e-12,
            "{o:?}"
        );
        assert_eq!(
            SearchElement::of(&Element::of(PitchClass::GoalLeftCrossbar)).offset([0.0, 0.0]),
            None
        );
    }

    proptest::proptest! {
        /// The search's offsets are the closest points' offsets, for every class and any
        /// pitch point (on and around the pitch, the arcs' centres included).
        #[test]
        fn search_offsets_agree_with_the_closest_points(
            x in -70.0f64..70.0,
            y in -50.0f64..50.0,
            k in 0usize..26,
            snap in 0usize..4,
        ) {
            let e = Element::of(PitchClass::ALL[k]);
            // Now and then the exact centre of an arc or a point on a line's end.
            let q = match (snap, e) {
                (0, Element::Arc { c, .. }) => c,
                (1, Element::Ground { a, .. }) => a,
                _ => [x, y],
            };
            let fast = SearchElement::of(&e).offset(q);
            match e.closest_ground(q) {
                None => proptest::prop_assert!(fast.is_none()),
                Some(m) => {
                    let o = fast.expect("a ground element has an offset");
                    proptest::prop_assert!(
                        (m[0] - q[0] - o[0]).abs() < 1e-9 && (m[1] - q[1] - o[1]).abs() < 1e-9,
                        "class {k} at {q:?}: {m:?} against offset {o:?}"
                    );
                }
            }
        }
    }
}
