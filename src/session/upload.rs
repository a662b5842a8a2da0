//! Uploading the result: write the frame, journal it, read it back, journal the verdict.
//!
//! The verdict uses the link's own tolerance (the resolution of its encoding), so that a frame
//! that comes back as the wire can carry it is accepted and anything else is not.

use nalgebra::Isometry3;

use super::error::SessionError;
use super::event::UploadVerified;
use super::live::Session;
use crate::drivers::{ControllerLink, FrameDifference, FrameTolerance, UserFrame};
use crate::pose::matrix_rows;

/// The verify event for a frame read back after `written`.
pub fn verdict(
    frame_number: u32,
    written: &Isometry3<f64>,
    read_back: &Isometry3<f64>,
    tolerance: &FrameTolerance,
) -> UploadVerified {
    let difference =
        FrameDifference::between(&UserFrame::new(*written), &UserFrame::new(*read_back));
    UploadVerified {
        frame_number,
        read_back: matrix_rows(read_back),
        position_error: difference.position_mm,
        angle_error_deg: difference.rotation_rad.to_degrees(),
        position_tolerance: tolerance.position_mm,
        angle_tolerance_deg: tolerance.rotation_rad.to_degrees(),
        ok: difference.within(tolerance),
    }
}

impl Session {
    /// Uploads the result over `link` and waits for it (the headless path; the TUI does the
    /// same steps on its feed thread): reads what the frame holds now, writes the new one,
    /// journals the write, reads it back and journals the verdict.
    pub fn upload(
        &mut self,
        link: &mut dyn ControllerLink,
    ) -> Result<UploadVerified, SessionError> {
        let (number, new) = self.upload_frame()?;
        let link_error = |err: crate::drivers::DriverError| SessionError::Link(err.to_string());
        let old = link.read_user_frame(number).ok().map(|f| f.pose);
        let frame = UserFrame::new(new);
        link.write_user_frame(number, &frame).map_err(link_error)?;
        self.record_written(number, old.as_ref(), &new)?;
        let back = link.read_user_frame(number).map_err(link_error)?;
        self.record_read_back(&back.pose, &link.frame_tolerance(&frame))
    }
}
