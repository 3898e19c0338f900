//! The paper's 20 conditions (model.md, "The paper's experiments").

use planner::Ellipse;
use serde::Serialize;

/// Which experiment a condition belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Ellipse,
    Circle,
    Isometric,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Ellipse => "ellipse",
            Kind::Circle => "circle",
            Kind::Isometric => "isometric",
        }
    }
}

/// Simulated length of every run (s) [paper].
pub const DURATION: f64 = 10.0;
/// Via points per cycle [paper].
pub const VIA_POINTS: usize = 36;
/// Communication step (s).
pub const STEP: f64 = 0.001;
/// Left workspace centre: 20 cm left, 35 cm forward [paper].
pub const LEFT: [f64; 2] = [-0.20, 0.35];
/// Right workspace centre: 15 cm right, 45 cm forward [paper].
pub const RIGHT: [f64; 2] = [0.15, 0.45];
/// Held hand position of the isometric runs [paper].
pub const ISOMETRIC_HAND: [f64; 2] = [0.0, 0.40];
/// Ellipse axes (m) [paper for the movements; chosen for isometric, model.md].
pub const ELLIPSE_AXES: [f64; 2] = [0.20, 0.10];
/// Circle diameter (m) [paper].
pub const CIRCLE_DIAMETER: f64 = 0.10;

/// One simulated condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// File-safe name, e.g. `ellipse_left_045deg_0.6hz`.
    pub name: String,
    pub kind: Kind,
    /// `left`, `right` or `isometric`.
    pub workspace: &'static str,
    /// Major-axis orientation from the frontal plane (deg); None for circles.
    pub orientation_deg: Option<f64>,
    /// Revolutions per second.
    pub rate_hz: f64,
    /// The equilibrium path.
    pub ellipse: Ellipse,
    /// α of R* (1/cm) for movements [paper]; None for isometric runs (R, no α).
    pub alpha: Option<f64>,
    /// Held hand position for isometric runs.
    pub isometric_hand: Option<[f64; 2]>,
}

impl Condition {
    pub fn period(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// α (1/cm) the paper used at each movement rate.
pub fn paper_alpha(rate_hz: f64) -> f64 {
    if (rate_hz - 0.6).abs() < 1e-9 {
        0.05
    } else if (rate_hz - 0.8).abs() < 1e-9 {
        0.01
    } else {
        0.0
    }
}

/// All 20 conditions, in the order of the report.
pub fn all() -> Vec<Condition> {
    let mut v = Vec::new();
    for rate in [0.6, 0.8] {
        for (ws, centre) in [("left", LEFT), ("right", RIGHT)] {
            for deg in [0.0_f64, 45.0, 90.0, 135.0] {
                v.push(Condition {
                    name: format!("ellipse_{ws}_{:03}deg_{rate:.1}hz", deg as u32),
                    kind: Kind::Ellipse,
                    workspace: ws,
                    orientation_deg: Some(deg),
                    rate_hz: rate,
                    ellipse: Ellipse {
                        centre,
                        axes: ELLIPSE_AXES,
                        orientation: deg.to_radians(),
                    },
                    alpha: Some(paper_alpha(rate)),
                    isometric_hand: None,
                });
            }
        }
    }
    for rate in [0.6, 0.8] {
        v.push(Condition {
            name: format!("circle_{rate:.1}hz"),
            kind: Kind::Circle,
            workspace: "left",
            orientation_deg: None,
            rate_hz: rate,
            ellipse: Ellipse::circle(LEFT, CIRCLE_DIAMETER),
            alpha: Some(paper_alpha(rate)),
            isometric_hand: None,
        });
    }
    for rate in [1.5, 2.0] {
        v.push(Condition {
            name: format!("isometric_{rate:.1}hz"),
            kind: Kind::Isometric,
            workspace: "isometric",
            orientation_deg: Some(0.0),
            rate_hz: rate,
            ellipse: Ellipse {
                centre: ISOMETRIC_HAND,
                axes: ELLIPSE_AXES,
                orientation: 0.0,
            },
            alpha: None,
            isometric_hand: Some(ISOMETRIC_HAND),
        });
    }
    v
}
