//! The one place the session talks to the calibration core: a method's roles, and `solve`.
//!
//! TEMPORARY: until the calibration core is merged, the roles come from design.md's table and
//! solving answers that the core is missing.

use super::error::SessionError;
use super::plan::RolePlan;

fn role(name: &str, min: usize, max: Option<usize>, hint: &str) -> RolePlan {
    RolePlan {
        name: name.to_string(),
        min,
        planned: min,
        max,
        hint: hint.to_string(),
        targets: Vec::new(),
    }
}

/// The roles of a method, in touch order.
pub fn roles(method: &str) -> Result<Vec<RolePlan>, SessionError> {
    Ok(match method {
        "three-point" => vec![
            role("origin", 1, None, "the part's origin"),
            role("x_axis", 1, None, "a point along +X"),
            role("xy_plane", 1, None, "a point on the +Y side"),
        ],
        "four-point" => vec![
            role("orient_origin", 1, None, "a point to orient from"),
            role("x_axis", 1, None, "a point along +X"),
            role("xy_plane", 1, None, "a point on the +Y side"),
            role("origin", 1, None, "the real origin"),
        ],
        "orthogonal-planes" => vec![
            role("plane_1", 3, None, "anywhere on face 1 (the Z face)"),
            role("plane_2", 2, None, "anywhere on face 2 (the X face)"),
            role("plane_3", 1, None, "anywhere on face 3"),
        ],
        "circle-datum" => vec![
            role("circle", 3, None, "around the circle's edge"),
            role("feature", 1, Some(1), "the feature that sets +X"),
        ],
        "best-fit" => vec![role("points", 3, None, "each reference point in turn")],
        "tcp" => vec![role(
            "flange_poses",
            4,
            None,
            "the fixed point, each time from another orientation",
        )],
        other => return Err(SessionError::Method(other.to_string())),
    })
}

/// Solves a points file (design.md's document) and answers design.md's result JSON.
pub fn solve(_points: &serde_json::Value) -> Result<serde_json::Value, SessionError> {
    Err(SessionError::Solve(
        "the calibration core is not part of this build yet".to_string(),
    ))
}
