//! The pitch model in the SoccerNet convention (DESIGN.md section 3).
//!
//! Metres, origin at the centre spot, x towards the right goal, y towards the main camera (the
//! far touchline is y = -34), z down. The 26 annotated marking classes, each with its exact
//! geometry, sampled as polylines at a chosen spacing, and the left/right mirror map of class
//! names (the half-turn about the centre spot), which the calibration metric uses.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use crate::geom::WorldPoint;

/// Pitch length (goal line to goal line), metres.
pub const LENGTH_M: f64 = 105.0;
/// Pitch width (touchline to touchline), metres.
pub const WIDTH_M: f64 = 68.0;
pub const HALF_LENGTH_M: f64 = LENGTH_M / 2.0;
pub const HALF_WIDTH_M: f64 = WIDTH_M / 2.0;
pub const PENALTY_AREA_DEPTH_M: f64 = 16.5;
pub const PENALTY_AREA_WIDTH_M: f64 = 40.32;
pub const GOAL_AREA_DEPTH_M: f64 = 5.5;
pub const GOAL_AREA_WIDTH_M: f64 = 18.32;
pub const CIRCLE_RADIUS_M: f64 = 9.15;
pub const PENALTY_MARK_DISTANCE_M: f64 = 11.0;
pub const GOAL_WIDTH_M: f64 = 7.32;
pub const GOAL_HEIGHT_M: f64 = 2.44;

/// The 26 annotated classes of pitch markings and goal parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PitchClass {
    SideLineTop,
    SideLineBottom,
    SideLineLeft,
    SideLineRight,
    MiddleLine,
    CircleCentral,
    BigRectLeftMain,
    BigRectLeftTop,
    BigRectLeftBottom,
    BigRectRightMain,
    BigRectRightTop,
    BigRectRightBottom,
    SmallRectLeftMain,
    SmallRectLeftTop,
    SmallRectLeftBottom,
    SmallRectRightMain,
    SmallRectRightTop,
    SmallRectRightBottom,
    CircleLeft,
    CircleRight,
    GoalLeftCrossbar,
    GoalLeftPostLeft,
    GoalLeftPostRight,
    GoalRightCrossbar,
    GoalRightPostLeft,
    GoalRightPostRight,
}

/// The shape of one class: straight segments (possibly off the ground) or a circular arc on the
/// ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClassGeometry {
    Segment {
        from: WorldPoint,
        to: WorldPoint,
    },
    /// Arc of `radius_m` about (`cx_m`, `cy_m`), from `start_rad` to `end_rad` (counter-clockwise
    /// in the x-y plane; angle 0 along +x).
    Arc {
        cx_m: f64,
        cy_m: f64,
        radius_m: f64,
        start_rad: f64,
        end_rad: f64,
    },
}

/// Error for an unknown class name.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("unknown pitch class name {0:?}")]
pub struct UnknownPitchClass(pub String);

impl PitchClass {
    /// All 26 classes, in a fixed order.
    pub const ALL: [PitchClass; 26] = [
        PitchClass::SideLineTop,
        PitchClass::SideLineBottom,
        PitchClass::SideLineLeft,
        PitchClass::SideLineRight,
        PitchClass::MiddleLine,
        PitchClass::CircleCentral,
        PitchClass::BigRectLeftMain,
        PitchClass::BigRectLeftTop,
        PitchClass::BigRectLeftBottom,
        PitchClass::BigRectRightMain,
        PitchClass::BigRectRightTop,
        PitchClass::BigRectRightBottom,
        PitchClass::SmallRectLeftMain,
        PitchClass::SmallRectLeftTop,
        PitchClass::SmallRectLeftBottom,
        PitchClass::SmallRectRightMain,
        PitchClass::SmallRectRightTop,
        PitchClass::SmallRectRightBottom,
        PitchClass::CircleLeft,
        PitchClass::CircleRight,
        PitchClass::GoalLeftCrossbar,
        PitchClass::GoalLeftPostLeft,
        PitchClass::GoalLeftPostRight,
        PitchClass::GoalRightCrossbar,
        PitchClass::GoalRightPostLeft,
        PitchClass::GoalRightPostRight,
    ];

    /// The class name exactly as the annotations spell it (note the trailing space of
    /// `"Goal left post left "`).
    pub fn name(self) -> &'static str {
        use PitchClass::*;
        match self {
            SideLineTop => "Side line top",
            SideLineBottom => "Side line bottom",
            SideLineLeft => "Side line left",
            SideLineRight => "Side line right",
            MiddleLine => "Middle line",
            CircleCentral => "Circle central",
            BigRectLeftMain => "Big rect. left main",
            BigRectLeftTop => "Big rect. left top",
            BigRectLeftBottom => "Big rect. left bottom",
            BigRectRightMain => "Big rect. right main",
            BigRectRightTop => "Big rect. right top",
            BigRectRightBottom => "Big rect. right bottom",
            SmallRectLeftMain => "Small rect. left main",
            SmallRectLeftTop => "Small rect. left top",
            SmallRectLeftBottom => "Small rect. left bottom",
            SmallRectRightMain => "Small rect. right main",
            SmallRectRightTop => "Small rect. right top",
            SmallRectRightBottom => "Small rect. right bottom",
            CircleLeft => "Circle left",
            CircleRight => "Circle right",
            GoalLeftCrossbar => "Goal left crossbar",
            GoalLeftPostLeft => "Goal left post left ",
            GoalLeftPostRight => "Goal left post right",
            GoalRightCrossbar => "Goal right crossbar",
            GoalRightPostLeft => "Goal right post left",
            GoalRightPostRight => "Goal right post right",
        }
    }

    /// The class this one becomes under the half-turn about the centre spot
    /// ((x, y) -> (-x, -y)): left <-> right and top <-> bottom.
    pub fn mirror(self) -> PitchClass {
        use PitchClass::*;
        match self {
            SideLineTop => SideLineBottom,
            SideLineBottom => SideLineTop,
            SideLineLeft => SideLineRight,
            SideLineRight => SideLineLeft,
            MiddleLine => MiddleLine,
            CircleCentral => CircleCentral,
            BigRectLeftMain => BigRectRightMain,
            BigRectLeftTop => BigRectRightBottom,
            BigRectLeftBottom => BigRectRightTop,
            BigRectRightMain => BigRectLeftMain,
            BigRectRightTop => BigRectLeftBottom,
            BigRectRightBottom => BigRectLeftTop,
            SmallRectLeftMain => SmallRectRightMain,
            SmallRectLeftTop => SmallRectRightBottom,
            SmallRectLeftBottom => SmallRectRightTop,
            SmallRectRightMain => SmallRectLeftMain,
            SmallRectRightTop => SmallRectLeftBottom,
            SmallRectRightBottom => SmallRectLeftTop,
            CircleLeft => CircleRight,
            CircleRight => CircleLeft,
            GoalLeftCrossbar => GoalRightCrossbar,
            GoalLeftPostLeft => GoalRightPostLeft,
            GoalLeftPostRight => GoalRightPostRight,
            GoalRightCrossbar => GoalLeftCrossbar,
            GoalRightPostLeft => GoalLeftPostLeft,
            GoalRightPostRight => GoalLeftPostRight,
        }
    }

    /// True for the goal parts, which are off the ground.
    pub fn is_goal(self) -> bool {
        use PitchClass::*;
        matches!(
            self,
            GoalLeftCrossbar
                | GoalLeftPostLeft
                | GoalLeftPostRight
                | GoalRightCrossbar
                | GoalRightPostLeft
                | GoalRightPostRight
        )
    }

    /// True for circles and arcs.
    pub fn is_arc(self) -> bool {
        matches!(
            self,
            PitchClass::CircleCentral | PitchClass::CircleLeft | PitchClass::CircleRight
        )
    }

    /// Exact geometry of the class.
    pub fn geometry(self) -> ClassGeometry {
        use PitchClass::*;
        let seg = |x0: f64, y0: f64, z0: f64, x1: f64, y1: f64, z1: f64| ClassGeometry::Segment {
            from: WorldPoint::new(x0, y0, z0),
            to: WorldPoint::new(x1, y1, z1),
        };
        let hl = HALF_LENGTH_M;
        let hw = HALF_WIDTH_M;
        let big_x = hl - PENALTY_AREA_DEPTH_M; // 36
        let big_y = PENALTY_AREA_WIDTH_M / 2.0; // 20.16
        let small_x = hl - GOAL_AREA_DEPTH_M; // 47
        let small_y = GOAL_AREA_WIDTH_M / 2.0; // 9.16
        let post_y = GOAL_WIDTH_M / 2.0; // 3.66
        let bar_z = -GOAL_HEIGHT_M;
        let mark_x = hl - PENALTY_MARK_DISTANCE_M; // 41.5
                                                   // Half-angle of the penalty arc outside the penalty area: cos = (36 - 41.5 ... ) / r.
        let arc_half = ((mark_x - big_x) / CIRCLE_RADIUS_M).acos();
        match self {
            SideLineTop => seg(-hl, -hw, 0.0, hl, -hw, 0.0),
            SideLineBottom => seg(-hl, hw, 0.0, hl, hw, 0.0),
            SideLineLeft => seg(-hl, -hw, 0.0, -hl, hw, 0.0),
            SideLineRight => seg(hl, -hw, 0.0, hl, hw, 0.0),
            MiddleLine => seg(0.0, -hw, 0.0, 0.0, hw, 0.0),
            CircleCentral => ClassGeometry::Arc {
                cx_m: 0.0,
                cy_m: 0.0,
                radius_m: CIRCLE_RADIUS_M,
                start_rad: 0.0,
                end_rad: 2.0 * PI,
            },
            BigRectLeftMain => seg(-big_x, -big_y, 0.0, -big_x, big_y, 0.0),
            BigRectLeftTop => seg(-hl, -big_y, 0.0, -big_x, -big_y, 0.0),
            BigRectLeftBottom => seg(-hl, big_y, 0.0, -big_x, big_y, 0.0),
            BigRectRightMain => seg(big_x, -big_y, 0.0, big_x, big_y, 0.0),
            BigRectRightTop => seg(big_x, -big_y, 0.0, hl, -big_y, 0.0),
            BigRectRightBottom => seg(big_x, big_y, 0.0, hl, big_y, 0.0),
            SmallRectLeftMain => seg(-small_x, -small_y, 0.0, -small_x, small_y, 0.0),
            SmallRectLeftTop => seg(-hl, -small_y, 0.0, -small_x, -small_y, 0.0),
            SmallRectLeftBottom => seg(-hl, small_y, 0.0, -small_x, small_y, 0.0),
            SmallRectRightMain => seg(small_x, -small_y, 0.0, small_x, small_y, 0.0),
            SmallRectRightTop => seg(small_x, -small_y, 0.0, hl, -small_y, 0.0),
            SmallRectRightBottom => seg(small_x, small_y, 0.0, hl, small_y, 0.0),
            CircleLeft => ClassGeometry::Arc {
                cx_m: -mark_x,
                cy_m: 0.0,
                radius_m: CIRCLE_RADIUS_M,
                start_rad: -arc_half,
                end_rad: arc_half,
            },
            CircleRight => ClassGeometry::Arc {
                cx_m: mark_x,
                cy_m: 0.0,
                radius_m: CIRCLE_RADIUS_M,
                start_rad: PI - arc_half,
                end_rad: PI + arc_half,
            },
            GoalLeftCrossbar => seg(-hl, -post_y, bar_z, -hl, post_y, bar_z),
            GoalLeftPostLeft => seg(-hl, post_y, 0.0, -hl, post_y, bar_z),
            GoalLeftPostRight => seg(-hl, -post_y, 0.0, -hl, -post_y, bar_z),
            GoalRightCrossbar => seg(hl, -post_y, bar_z, hl, post_y, bar_z),
            GoalRightPostLeft => seg(hl, -post_y, 0.0, hl, -post_y, bar_z),
            GoalRightPostRight => seg(hl, post_y, 0.0, hl, post_y, bar_z),
        }
    }

    /// The class sampled as a polyline with consecutive points at most `spacing_m` apart
    /// (both ends included; a full circle is closed: its last point equals its first).
    ///
    /// # Panics
    /// If `spacing_m` is not a positive finite number.
    pub fn sample(self, spacing_m: f64) -> Vec<WorldPoint> {
        assert!(
            spacing_m.is_finite() && spacing_m > 0.0,
            "spacing_m must be positive, got {spacing_m}"
        );
        match self.geometry() {
            ClassGeometry::Segment { from, to } => {
                let len = ((to.x_m - from.x_m).powi(2)
                    + (to.y_m - from.y_m).powi(2)
                    + (to.z_m - from.z_m).powi(2))
                .sqrt();
                let n = (len / spacing_m).ceil().max(1.0) as usize;
                (0..=n)
                    .map(|i| {
                        let t = i as f64 / n as f64;
                        WorldPoint::new(
                            from.x_m + t * (to.x_m - from.x_m),
                            from.y_m + t * (to.y_m - from.y_m),
                            from.z_m + t * (to.z_m - from.z_m),
                        )
                    })
                    .collect()
            }
            ClassGeometry::Arc {
                cx_m,
                cy_m,
                radius_m,
                start_rad,
                end_rad,
            } => {
                let len = radius_m * (end_rad - start_rad);
                let n = (len / spacing_m).ceil().max(1.0) as usize;
                (0..=n)
                    .map(|i| {
                        let a = start_rad + (end_rad - start_rad) * i as f64 / n as f64;
                        WorldPoint::new(cx_m + radius_m * a.cos(), cy_m + radius_m * a.sin(), 0.0)
                    })
                    .collect()
            }
        }
    }
}

impl fmt::Display for PitchClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PitchClass {
    type Err = UnknownPitchClass;

    /// Parses a class name exactly as spelled in the annotations.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        PitchClass::ALL
            .iter()
            .copied()
            .find(|c| c.name() == s)
            .ok_or_else(|| UnknownPitchClass(s.to_string()))
    }
}

/// Applies the half-turn to a point: (x, y, z) -> (-x, -y, z).
pub fn half_turn(p: WorldPoint) -> WorldPoint {
    WorldPoint::new(-p.x_m, -p.y_m, p.z_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: WorldPoint, b: WorldPoint) -> bool {
        (a.x_m - b.x_m).abs() < 1e-9 && (a.y_m - b.y_m).abs() < 1e-9 && (a.z_m - b.z_m).abs() < 1e-9
    }

    #[test]
    fn there_are_26_distinct_names_and_they_parse_back() {
        let mut names: Vec<&str> = PitchClass::ALL.iter().map(|c| c.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 26);
        for c in PitchClass::ALL {
            assert_eq!(c.name().parse::<PitchClass>().unwrap(), c);
        }
        assert_eq!(PitchClass::GoalLeftPostLeft.name(), "Goal left post left ");
        assert!("Goal left post left".parse::<PitchClass>().is_err());
    }

    #[test]
    fn mirror_is_an_involution_and_matches_the_half_turn_of_the_geometry() {
        for c in PitchClass::ALL {
            assert_eq!(c.mirror().mirror(), c);
            // The half-turn of the samples of c is the set of samples of mirror(c).
            let mine: Vec<WorldPoint> = c.sample(0.5).into_iter().map(half_turn).collect();
            let theirs = c.mirror().sample(0.5);
            for p in &mine {
                let nearest = theirs
                    .iter()
                    .map(|q| {
                        ((p.x_m - q.x_m).powi(2)
                            + (p.y_m - q.y_m).powi(2)
                            + (p.z_m - q.z_m).powi(2))
                        .sqrt()
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    nearest <= 0.5,
                    "{c}: half-turn point {p:?} is {nearest} m off {}",
                    c.mirror()
                );
            }
        }
    }

    #[test]
    fn key_geometry_is_exact() {
        let ClassGeometry::Segment { from, to } = PitchClass::BigRectLeftMain.geometry() else {
            panic!("segment expected")
        };
        assert!(close(from, WorldPoint::new(-36.0, -20.16, 0.0)));
        assert!(close(to, WorldPoint::new(-36.0, 20.16, 0.0)));
        let ClassGeometry::Segment { from, .. } = PitchClass::GoalLeftPostLeft.geometry() else {
            panic!("segment expected")
        };
        assert!(close(from, WorldPoint::new(-52.5, 3.66, 0.0)));
        let ClassGeometry::Segment { from, .. } = PitchClass::GoalRightPostLeft.geometry() else {
            panic!("segment expected")
        };
        assert!(close(from, WorldPoint::new(52.5, -3.66, 0.0)));
        // The penalty arc ends exactly on the penalty-area line x = -36, 9.15 m from the mark.
        let arc = PitchClass::CircleLeft.sample(0.2);
        for p in [arc[0], *arc.last().unwrap()] {
            assert!((p.x_m + 36.0).abs() < 1e-9);
            assert!(((p.x_m + 41.5).powi(2) + p.y_m.powi(2)).sqrt() - 9.15 < 1e-9);
        }
        assert!(arc.iter().all(|p| p.x_m >= -36.0 - 1e-9));
        let central = PitchClass::CircleCentral.sample(0.2);
        assert!(close(central[0], *central.last().unwrap()));
    }

    #[test]
    fn sampling_respects_the_spacing() {
        for c in PitchClass::ALL {
            for spacing in [0.2, 0.9, 5.0] {
                let pts = c.sample(spacing);
                assert!(pts.len() >= 2);
                for w in pts.windows(2) {
                    let d = ((w[0].x_m - w[1].x_m).powi(2)
                        + (w[0].y_m - w[1].y_m).powi(2)
                        + (w[0].z_m - w[1].z_m).powi(2))
                    .sqrt();
                    assert!(d <= spacing + 1e-9, "{c} spacing {spacing}: step {d}");
                }
            }
        }
        // A side line at 0.9 m: 105 / 0.9 -> 117 steps.
        assert_eq!(PitchClass::SideLineTop.sample(0.9).len(), 118);
    }
}
