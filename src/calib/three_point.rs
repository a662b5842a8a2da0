//! Three-point user frame, as the FANUC, KUKA, ABB, Yaskawa and UR pendants teach it.
//!
//! The origin is at the `origin` touch; +X points from it toward the `x_axis` touch; the
//! `xy_plane` touch lies in the XY plane on the +Y side; Z = X × Y. With one touch per role
//! this is exactly the pendants' frame: `X = (x - o)/|x - o|`, `Y` the unit component of
//! `(p - o)` perpendicular to X, `Z = X × Y`.
//!
//! More touches are fitted by least squares, each stage anchored on the one before, so that
//! the origin stays where the origin touches are:
//! - origin: the mean of the `origin` touches;
//! - X: the line through the origin that is nearest (least squares) to the `x_axis` touches,
//!   pointing toward them;
//! - Y: in the plane that contains the X axis and is nearest to the `xy_plane` touches,
//!   perpendicular to X, pointing to their side.
//!
//! None of this depends on the order of the touches inside a role.

use nalgebra::{Point3, Unit, Vector3};

use super::fit::{Builder, FrameFit, index_of_min, require};
use super::geometry::{Principal, centroid, frame_from_xz, orient_toward, perpendicular};
use super::limits::DEGENERATE_MM;
use super::{CalibError, Degeneracy, Method, Touch};

/// The axes of a three-point (or four-point) frame, anchored at the mean of the anchor role.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axes {
    /// The mean of the anchor touches.
    pub anchor: Point3<f64>,
    /// +X.
    pub x: Unit<Vector3<f64>>,
    /// +Z = X × Y.
    pub z: Unit<Vector3<f64>>,
}

/// The three-point frame of the touches (base coordinates, mm) and its quality.
pub fn frame(
    origin: &[Point3<f64>],
    x_axis: &[Point3<f64>],
    xy_plane: &[Point3<f64>],
) -> Result<FrameFit, CalibError> {
    let mut builder = Builder::default();
    let axes = axes(
        &mut builder,
        Method::ThreePoint,
        "origin",
        origin,
        x_axis,
        xy_plane,
    )?;
    Ok(builder.finish(frame_from_xz(&axes.anchor, &axes.x, &axes.z)))
}

/// The pendant axes from an anchor role (`origin`, or four-point's `orient_origin`), the
/// `x_axis` and the `xy_plane` touches; adds their residuals and levers to `builder`.
pub(crate) fn axes(
    builder: &mut Builder,
    method: Method,
    anchor_role: &str,
    anchor: &[Point3<f64>],
    x_axis: &[Point3<f64>],
    xy_plane: &[Point3<f64>],
) -> Result<Axes, CalibError> {
    require(method, anchor_role, anchor)?;
    require(method, "x_axis", x_axis)?;
    require(method, "xy_plane", xy_plane)?;
    let o = centroid(anchor);

    let along = Principal::of(x_axis.iter().map(|p| p - o));
    if along.rms(0) < DEGENERATE_MM {
        let i = index_of_min(x_axis, |p| (p - o).norm());
        return Err(CalibError::degenerate(
            Touch::point("x_axis", i),
            Degeneracy::Coincident,
            format!(
                "coincides with {anchor_role} ({:.4} mm apart): touch it farther along +X",
                (x_axis[i] - o).norm()
            ),
        ));
    }
    let x = orient_toward(&along.axes[0], x_axis.iter().map(|p| p - o)).ok_or_else(|| {
        CalibError::degenerate(
            Touch::role("x_axis"),
            Degeneracy::Unoriented,
            format!(
                "the x_axis touches lie on both sides of {anchor_role}: touch them all on the +X side"
            ),
        )
    })?;

    let off_axis: Vec<Vector3<f64>> = xy_plane
        .iter()
        .map(|p| perpendicular(&(p - o), &x))
        .collect();
    let across = Principal::of(off_axis.iter().copied());
    if across.rms(0) < DEGENERATE_MM {
        let i = index_of_min(xy_plane, |p| perpendicular(&(p - o), &x).norm());
        return Err(CalibError::degenerate(
            Touch::point("xy_plane", i),
            Degeneracy::Collinear,
            format!(
                "lies on the X axis ({:.4} mm from the line {anchor_role} to x_axis): touch a \
                 point well to the +Y side of that line",
                off_axis[i].norm()
            ),
        ));
    }
    let y_axis = Unit::new_normalize(perpendicular(&across.axes[0], &x));
    let y = orient_toward(&y_axis, off_axis.iter().copied()).ok_or_else(|| {
        CalibError::degenerate(
            Touch::role("xy_plane"),
            Degeneracy::Unoriented,
            "the xy_plane touches lie on both sides of the X axis: touch them all on the +Y side",
        )
    })?;
    let z = Unit::new_normalize(x.cross(&y));

    builder.residuals(
        anchor_role,
        &format!("the mean of the {anchor_role} touches"),
        anchor.iter().map(|p| (p - o).norm()),
    );
    builder.residuals(
        "x_axis",
        "the X axis",
        x_axis.iter().map(|p| perpendicular(&(p - o), &x).norm()),
    );
    builder.residuals(
        "xy_plane",
        "the XY plane",
        xy_plane.iter().map(|p| (p - o).dot(&z).abs()),
    );
    builder.lever(
        "x_axis",
        "the X direction",
        along.values[0],
        Some(index_of_min(x_axis, |p| (p - o).dot(&x).abs())),
        &format!("touch it farther from {anchor_role} along +X (50 mm or more)"),
    );
    builder.lever(
        "xy_plane",
        "the turn about X",
        across.values[0],
        Some(index_of_min(xy_plane, |p| {
            perpendicular(&(p - o), &x).norm()
        })),
        "touch it farther from the X axis, on the +Y side (50 mm or more)",
    );
    Ok(Axes { anchor: o, x, z })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_design_example_gives_the_pendant_frame() {
        let fit = frame(
            &[Point3::new(0.0, 0.0, 0.0)],
            &[Point3::new(300.0, 0.0, 0.0)],
            &[Point3::new(0.0, 200.0, 0.0)],
        )
        .unwrap();
        assert!(
            (fit.frame.to_homogeneous() - nalgebra::Matrix4::identity())
                .abs()
                .max()
                < 1e-15
        );
        assert!(fit.warnings.is_empty());
        assert_eq!(fit.residuals.len(), 3);
    }

    #[test]
    fn a_point_below_the_x_axis_turns_y_round() {
        let fit = frame(
            &[Point3::new(0.0, 0.0, 0.0)],
            &[Point3::new(300.0, 0.0, 0.0)],
            &[Point3::new(50.0, -200.0, 0.0)],
        )
        .unwrap();
        let r = fit.frame.rotation.to_rotation_matrix();
        assert!((r.matrix().column(1) - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-15);
        assert!((r.matrix().column(2) - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    }

    #[test]
    fn close_touches_warn_with_the_touch_to_redo() {
        let fit = frame(
            &[Point3::new(0.0, 0.0, 0.0)],
            &[Point3::new(20.0, 0.0, 0.0)],
            &[Point3::new(0.0, 200.0, 0.0)],
        )
        .unwrap();
        assert_eq!(fit.warnings.len(), 1);
        assert_eq!(fit.warnings[0].role.as_deref(), Some("x_axis"));
        assert_eq!(fit.warnings[0].index, Some(0));
    }
}
