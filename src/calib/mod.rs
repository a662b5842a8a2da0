//! The calibration core: pure math that turns touched points into frames and corrections.
//!
//! No I/O, no clock, no global state: points (and flange poses) in, frames with quality
//! figures out. Lengths are mm, angles radians inside (degrees in reports).
//!
//! | method | file | frame |
//! |---|---|---|
//! | [`Method::ThreePoint`] | [`three_point`] | the pendants' three-point frame |
//! | [`Method::FourPoint`] | [`four_point`] | three-point axes, origin at a fourth point |
//! | [`Method::OrthogonalPlanes`] | [`orthogonal_planes`] | 3-2-1 from three faces |
//! | [`Method::CircleDatum`] | [`circle_datum`] | a circle's centre and normal, X to a feature |
//! | [`Method::BestFit`] | [`best_fit`] | the rigid `delta` between nominal and measured points |
//! | [`Method::Tcp`] | [`tcp`] | the tool offset from flange poses on one point |
//!
//! Shared geometry (plane, line and circle fits, plane intersection, orientation rules) is
//! in [`geometry`]. Every method takes more touches than its minimum and fits them by least
//! squares, and no result depends on the order of the touches inside a role; the rule that
//! gives each normal its direction is documented in the method's module.
//!
//! [`solve`] runs a whole [`PointsFile`] (nominal and measured sides, corrections) into a
//! [`Solution`] that serialises to the result JSON of `design.md`; [`points_file::parse`]
//! reads the file's text and [`report::text`] writes the technician's report.

mod error;
mod fit;
mod method;
mod solution;
mod solve;

pub mod best_fit;
pub mod circle_datum;
pub mod four_point;
pub mod geometry;
pub mod limits;
pub mod orthogonal_planes;
pub mod points_file;
pub mod report;
pub mod tcp;
pub mod three_point;

pub use error::{CalibError, Degeneracy, Side, Touch};
pub use fit::FrameFit;
pub use method::{Method, RoleSpec};
pub use points_file::{PointsFile, PointsFileError, Roles, Units};
pub use solution::{
    CircleQuality, FaceAngle, Frame, FrameSolution, Lever, PlaneQuality, PointResidual, Quality,
    Residuals, Solution, ToolSolution, VendorFrame, Warning,
};
pub use solve::solve;
