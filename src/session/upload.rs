//! Uploading the result: whether the frame read back is the frame written.

use nalgebra::Isometry3;

/// The read-back origin may differ from the written one by this much (mm): the coarsest wire
/// format in use (three decimals in mm, f32 near 2 m) stays well inside it.
pub const POSITION_TOLERANCE_MM: f64 = 0.01;

/// The read-back orientation may differ from the written one by this much (deg).
pub const ANGLE_TOLERANCE_DEG: f64 = 0.001;

/// How a read-back compares with what was written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameCheck {
    /// Distance between the origins (mm).
    pub position_error: f64,
    /// Angle of the rotation between the orientations (deg).
    pub angle_error_deg: f64,
    /// Both within tolerance.
    pub ok: bool,
}

/// Compares a read-back frame with the written one.
pub fn verdict(written: &Isometry3<f64>, read_back: &Isometry3<f64>) -> FrameCheck {
    let position_error = (written.translation.vector - read_back.translation.vector).norm();
    let angle_error_deg = written.rotation.angle_to(&read_back.rotation).to_degrees();
    FrameCheck {
        position_error,
        angle_error_deg,
        ok: position_error <= POSITION_TOLERANCE_MM && angle_error_deg <= ANGLE_TOLERANCE_DEG,
    }
}
