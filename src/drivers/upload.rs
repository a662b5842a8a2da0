//! Uploading a user frame: write it, read it back, compare within the encoding's resolution.

use serde::Serialize;

use super::{ControllerLink, DriverError, FrameDifference, FrameTolerance, UserFrame};

/// What an upload wrote and read back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UploadReport {
    /// The user frame number.
    pub number: u32,
    /// How far the read-back is from the frame written.
    pub difference: FrameDifference,
    /// What the link's encoding allows.
    pub tolerance: FrameTolerance,
}

/// Writes `frame` as user frame `number`, reads it back and checks that it matches within the
/// link's resolution; a mismatch is [`DriverError::ReadBackMismatch`].
pub fn upload_and_verify(
    link: &mut dyn ControllerLink,
    number: u32,
    frame: &UserFrame,
) -> Result<(UploadReport, UserFrame), DriverError> {
    link.write_user_frame(number, frame)?;
    let back = link.read_user_frame(number)?;
    let difference = FrameDifference::between(frame, &back);
    let tolerance = link.frame_tolerance(frame);
    if !difference.within(&tolerance) {
        return Err(DriverError::ReadBackMismatch {
            number,
            detail: format!(
                "the frame read back is {:.6} mm and {:.6}° from the one written; the encoding \
                 allows {:.6} mm and {:.6}°",
                difference.position_mm,
                difference.rotation_rad.to_degrees(),
                tolerance.position_mm,
                tolerance.rotation_rad.to_degrees()
            ),
        });
    }
    Ok((
        UploadReport {
            number,
            difference,
            tolerance,
        },
        back,
    ))
}
