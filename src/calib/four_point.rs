//! Four-point user frame (FANUC's four-point method): the axes as three-point from
//! `orient_origin`, `x_axis` and `xy_plane`, with the origin moved to the `origin` touch.
//!
//! It serves when the origin is a point the tool cannot reach while orienting (inside a
//! pocket, under a clamp): the axes come from reachable points, the origin from a fourth.
//! Several touches per role are fitted as in [`three_point`](super::three_point); the
//! origin is the mean of the `origin` touches.

use nalgebra::Point3;

use super::fit::{Builder, FrameFit, require};
use super::geometry::{centroid, frame_from_xz};
use super::three_point::axes;
use super::{CalibError, Method};

/// The four-point frame of the touches (base coordinates, mm) and its quality.
pub fn frame(
    orient_origin: &[Point3<f64>],
    x_axis: &[Point3<f64>],
    xy_plane: &[Point3<f64>],
    origin: &[Point3<f64>],
) -> Result<FrameFit, CalibError> {
    let mut builder = Builder::default();
    let axes = axes(
        &mut builder,
        Method::FourPoint,
        "orient_origin",
        orient_origin,
        x_axis,
        xy_plane,
    )?;
    require(Method::FourPoint, "origin", origin)?;
    let o = centroid(origin);
    builder.residuals(
        "origin",
        "the mean of the origin touches",
        origin.iter().map(|p| (p - o).norm()),
    );
    Ok(builder.finish(frame_from_xz(&o, &axes.x, &axes.z)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn origin_moves_axes_stay() {
        let fit = frame(
            &[Point3::new(10.0, 10.0, 0.0)],
            &[Point3::new(310.0, 10.0, 0.0)],
            &[Point3::new(10.0, 210.0, 0.0)],
            &[Point3::new(-5.0, -6.0, 7.0)],
        )
        .unwrap();
        assert!(
            (fit.frame.translation.vector - nalgebra::Vector3::new(-5.0, -6.0, 7.0)).norm() < 1e-15
        );
        assert!(fit.frame.rotation.angle() < 1e-15);
    }
}
