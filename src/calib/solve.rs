//! `solve`: a points file in, the frames, corrections, residuals, quality and warnings out.

#![allow(non_snake_case)]

use nalgebra::{Isometry3, Point3, Unit, Vector3};

use super::fit::FrameFit;
use super::limits::{LARGE_CORRECTION_DEG, NOMINAL_RESIDUAL_WARN_MM, RADIUS_WARN_MM};
use super::points_file::{APPROACH_KEY, FLANGE_POSES_KEY, PointsFile, Roles};
use super::solution::{
    Frame, FrameSolution, Residuals, Solution, ToolSolution, VendorFrame, Warning, xyz,
};
use super::{
    CalibError, Method, Side, Touch, best_fit, circle_datum, four_point, orthogonal_planes, tcp,
    three_point,
};
use crate::pose;

/// Computes everything `teach-station solve` reports from a points file.
///
/// The nominal part frame `base_T_nominal` comes from the nominal points (fitted with the
/// same method), from `nominal_frame`, or is the identity; the measured frame from the
/// measured touches. For `best-fit`, the fit gives `delta` directly and `nominal_frame`
/// (default identity) is the frame the nominal points were programmed in. Lengths in `m`
/// are converted to mm; every result is in mm.
pub fn solve(file: &PointsFile) -> Result<Solution, CalibError> {
    let scale = file.units.mm_per_unit();
    check_roles(file.method, Side::Measured, &file.measured)?;
    if let Some(nominal) = &file.nominal {
        check_roles(file.method, Side::Nominal, nominal)?;
    }
    match file.method {
        Method::Tcp => solve_tcp(file, scale),
        Method::BestFit => solve_best_fit(file, scale),
        _ => solve_frame(file, scale),
    }
}

/// Fails on roles the method does not know, and on roles it needs but the input lacks.
fn check_roles(method: Method, side: Side, roles: &Roles) -> Result<(), CalibError> {
    let unknown = |role: String| CalibError::UnknownRole {
        side,
        role,
        method,
        roles: method.role_names(),
    };
    if let Some(role) = roles.points.keys().find(|r| method.role(r).is_none()) {
        return Err(unknown(role.clone()));
    }
    if let Some(role) = roles.approach.keys().find(|r| method.role(r).is_none()) {
        return Err(unknown(format!("{APPROACH_KEY}.{role}")));
    }
    if method == Method::Tcp {
        if let Some(role) = roles.points.keys().next() {
            return Err(unknown(role.clone()));
        }
        if side == Side::Measured && roles.flange_poses.is_none() {
            return Err(missing(method, side, FLANGE_POSES_KEY));
        }
        return Ok(());
    }
    if roles.flange_poses.is_some() {
        return Err(unknown(FLANGE_POSES_KEY.to_string()));
    }
    match method
        .roles()
        .iter()
        .find(|spec| !roles.points.contains_key(spec.name))
    {
        Some(spec) => Err(missing(method, side, spec.name)),
        None => Ok(()),
    }
}

fn missing(method: Method, side: Side, role: &'static str) -> CalibError {
    CalibError::MissingRole {
        side,
        role,
        method,
        needs: method.role_names(),
    }
}

/// The points of a role in mm, each checked finite.
fn points(
    side: Side,
    roles: &Roles,
    role: &str,
    scale: f64,
) -> Result<Vec<Point3<f64>>, CalibError> {
    roles
        .role(role)
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let point = Point3::from(p.map(|v| v * scale));
            super::fit::check_finite(role, i, &point)
                .map(|()| point)
                .map_err(|err| err.on(side))
        })
        .collect()
}

/// The approach direction of a role, as a unit vector, when given.
fn approach(
    side: Side,
    roles: &Roles,
    role: &str,
) -> Result<Option<Unit<Vector3<f64>>>, CalibError> {
    let Some(v) = roles.approach.get(role) else {
        return Ok(None);
    };
    let problem = |problem: &str| CalibError::Approach {
        at: Touch {
            side: Some(side),
            role: role.to_string(),
            index: None,
        },
        problem: problem.to_string(),
    };
    let v = Vector3::from(*v);
    if !v.iter().all(|c| c.is_finite()) {
        return Err(problem("is not a finite vector"));
    }
    Unit::try_new(v, 1e-9)
        .map(Some)
        .ok_or_else(|| problem("has zero length: give the tool's direction as [x, y, z]"))
}

/// The frame of one side's touches with the method.
fn fit_side(method: Method, side: Side, roles: &Roles, scale: f64) -> Result<FrameFit, CalibError> {
    let get = |role: &str| points(side, roles, role, scale);
    let fit = match method {
        Method::ThreePoint => {
            three_point::frame(&get("origin")?, &get("x_axis")?, &get("xy_plane")?)
        }
        Method::FourPoint => four_point::frame(
            &get("orient_origin")?,
            &get("x_axis")?,
            &get("xy_plane")?,
            &get("origin")?,
        ),
        Method::OrthogonalPlanes => {
            orthogonal_planes::frame(&get("plane_1")?, &get("plane_2")?, &get("plane_3")?)
        }
        Method::CircleDatum => circle_datum::frame(
            &get("circle")?,
            &get("feature")?,
            approach(side, roles, "circle")?.as_ref(),
        ),
        Method::BestFit | Method::Tcp => {
            return Err(CalibError::Nominal(format!(
                "{method} does not build a frame from one side"
            )));
        }
    };
    fit.map_err(|err| err.on(side))
}

/// `nominal_frame` in mm, checked.
fn nominal_frame(file: &PointsFile, scale: f64) -> Result<Option<Isometry3<f64>>, CalibError> {
    let Some(rows) = file.nominal_frame else {
        return Ok(None);
    };
    let mut rows = rows;
    for row in rows.iter_mut().take(3) {
        row[3] *= scale;
    }
    Ok(Some(pose::isometry_from_rows(&rows, "nominal_frame")?))
}

fn solve_frame(file: &PointsFile, scale: f64) -> Result<Solution, CalibError> {
    let method = file.method;
    if file.nominal.is_some() && file.nominal_frame.is_some() {
        return Err(CalibError::Nominal(format!(
            "nominal and nominal_frame are both given: {method} takes either the nominal points \
             or the nominal frame, not both"
        )));
    }
    let mut warnings = Vec::new();
    let mut nominal_radius = None;
    let base_T_nominal = match (&file.nominal, nominal_frame(file, scale)?) {
        (Some(roles), _) => {
            let fit = fit_side(method, Side::Nominal, roles, scale)?;
            warnings.extend(nominal_warnings(&fit));
            nominal_radius = fit.quality.circle.as_ref().map(|c| c.radius);
            Some(fit.frame)
        }
        (None, frame) => frame,
    };
    let mut fit = fit_side(method, Side::Measured, &file.measured, scale)?;
    if let (Some(circle), Some(radius)) = (fit.quality.circle.as_mut(), nominal_radius) {
        circle.nominal_radius = Some(radius);
        if (circle.radius - radius).abs() > RADIUS_WARN_MM {
            fit.warnings.push(Warning::at(
                "circle",
                None,
                format!(
                    "the measured circle has radius {:.3} mm, the nominal {radius:.3} mm: wrong \
                     hole, or re-touch the circle",
                    circle.radius
                ),
            ));
        }
    }
    fit.warnings.extend(warnings);
    Ok(frame_solution(method, base_T_nominal, fit.frame, fit))
}

fn solve_best_fit(file: &PointsFile, scale: f64) -> Result<Solution, CalibError> {
    let nominal_roles = file.nominal.as_ref().ok_or_else(|| {
        CalibError::Nominal(
            "best-fit needs nominal.points: the nominal point that each measured point pairs with"
                .to_string(),
        )
    })?;
    let nominal = points(Side::Nominal, nominal_roles, "points", scale)?;
    let measured = points(Side::Measured, &file.measured, "points", scale)?;
    let fit = best_fit::fit(&nominal, &measured)?;
    let base_T_nominal = nominal_frame(file, scale)?;
    let base_T_measured = fit.frame * base_T_nominal.unwrap_or_else(Isometry3::identity);
    Ok(frame_solution(
        Method::BestFit,
        base_T_nominal,
        base_T_measured,
        fit,
    ))
}

/// The frame result: corrections from the two frames, and the large-correction warning.
fn frame_solution(
    method: Method,
    base_T_nominal: Option<Isometry3<f64>>,
    base_T_measured: Isometry3<f64>,
    fit: FrameFit,
) -> Solution {
    let mut warnings = fit.warnings;
    let known = base_T_nominal.is_some();
    let base_T_nominal = base_T_nominal.unwrap_or_else(Isometry3::identity);
    let nominal_T_measured = base_T_nominal.inverse() * base_T_measured;
    let delta = base_T_measured * base_T_nominal.inverse();
    let turn = nominal_T_measured.rotation.angle().to_degrees();
    if known && turn > LARGE_CORRECTION_DEG {
        warnings.push(Warning::general(format!(
            "the real part is turned {turn:.1}° from the nominal one: check that each role was \
             touched on the right feature"
        )));
    }
    Solution::Frame(FrameSolution {
        method,
        nominal_frame: Frame::of(&base_T_nominal),
        measured_frame: VendorFrame::of(&base_T_measured),
        correction: Frame::of(&nominal_T_measured),
        base_correction: Frame::of(&delta),
        residuals: Residuals::of(fit.residuals),
        quality: fit.quality,
        warnings,
    })
}

/// Warnings for nominal (CAD) points that do not fit their features: the CAD points are
/// inconsistent, so the nominal frame is not what the simulation meant.
fn nominal_warnings(fit: &FrameFit) -> Vec<Warning> {
    let mut worst: Vec<&super::solution::PointResidual> = Vec::new();
    for r in &fit.residuals {
        match worst.iter_mut().find(|w| w.role == r.role) {
            Some(w) if w.error < r.error => *w = r,
            Some(_) => {}
            None => worst.push(r),
        }
    }
    worst
        .into_iter()
        .filter(|w| w.error > NOMINAL_RESIDUAL_WARN_MM)
        .map(|w| {
            Warning::general(format!(
                "nominal.{}[{}] is {:.3} mm off its fitted feature: check the CAD points",
                w.role, w.index, w.error
            ))
        })
        .collect()
}

fn solve_tcp(file: &PointsFile, scale: f64) -> Result<Solution, CalibError> {
    if file.nominal.is_some() || file.nominal_frame.is_some() {
        return Err(CalibError::Nominal(
            "tcp takes no nominal part: give measured.flange_poses only".to_string(),
        ));
    }
    let raw = file.measured.flange_poses.as_deref().unwrap_or_default();
    let poses = raw
        .iter()
        .enumerate()
        .map(|(i, rows)| {
            let mut rows = *rows;
            for row in rows.iter_mut().take(3) {
                row[3] *= scale;
            }
            pose::isometry_from_rows(&rows, &format!("measured.{FLANGE_POSES_KEY}[{i}]"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let fit = tcp::tool(&poses).map_err(|err| err.on(Side::Measured))?;
    Ok(Solution::Tool(ToolSolution {
        method: Method::Tcp,
        tool: VendorFrame::of(&fit.flange_T_tcp),
        fixed_point: xyz(&fit.fixed_point),
        residuals: Residuals::of(fit.residuals),
        quality: fit.quality,
        warnings: fit.warnings,
    }))
}
