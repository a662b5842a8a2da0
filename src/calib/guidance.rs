//! Guidance: which touch to move, or where to add one, to gain the most, and by how much.
//!
//! Each method proposes a few changes a technician can make (move the `x_axis` touch
//! farther along X, spread a face's touches, add a best-fit point off the line, tilt the
//! tool about another axis...). Every change is **evaluated, not estimated**: the layout is
//! modified and its covariance propagated again through the very fit (see
//! [`uncertainty`](super::uncertainty)), and the change is reported with the factor by
//! which it cuts its figure (the worst-direction 95% angle error, origin error or tool
//! offset error). Changes that gain less than 1.25x are not reported; the best three are.
//!
//! Moves stay on the fitted feature (a point moved along X stays on the X axis) and go as
//! far as the layout's own extent (the largest distance between two touches: the part is
//! at least that big), or twice as far as now when that is farther. The same functions
//! work on a planned (nominal) layout before any touch is taken.

use nalgebra::{Isometry3, Matrix2, Point3, Rotation3, Translation3, Unit, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::Method;
use super::geometry::{centroid, perpendicular};
use super::layout::{Estimate, Layout};
use super::limits::{GUIDANCE_MIN_GAIN, MIN_LEVER_MM};
use super::stats::Z95;
use super::uncertainty::{Covariance, covariance, largest};

/// Changes reported at most.
const MAX_GUIDANCE: usize = 3;

/// The tilt of a proposed extra TCP pose, degrees.
const TCP_TILT_DEG: f64 = 30.0;

/// What a change does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Action {
    /// Move an existing touch.
    Move,
    /// Add a touch.
    Add,
    /// Touch the same point again (averaging).
    Repeat,
}

/// Which figure a change improves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// The worst-direction rotation error, 95%, degrees.
    Angle,
    /// The worst-direction origin error, 95%, mm.
    Origin,
    /// tcp: the worst-direction tool-offset error, 95%, mm.
    ToolOffset,
}

impl Figure {
    fn words(&self) -> (&'static str, &'static str) {
        match self {
            Figure::Angle => ("angle error", "°"),
            Figure::Origin => ("origin error", " mm"),
            Figure::ToolOffset => ("tool offset error", " mm"),
        }
    }

    /// The figure of a covariance: 1.96 times the worst-direction sigma.
    pub fn of(&self, c: &Covariance) -> f64 {
        match self {
            Figure::Angle => (Z95 * largest(&c.rotation()).0).to_degrees(),
            Figure::Origin | Figure::ToolOffset => Z95 * largest(&c.position()).0,
        }
    }
}

/// One piece of guidance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guidance {
    /// The role of the touch to move or add.
    pub role: String,
    /// The touch to move or repeat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub index: Option<usize>,
    /// Move, add or repeat.
    pub action: Action,
    /// The figure the change improves.
    pub figure: Figure,
    /// The figure now (95%, degrees or mm).
    pub now: f64,
    /// The figure after the change.
    pub after: f64,
    /// `now / after`.
    pub factor: f64,
    /// Where to touch, base coordinates, mm (tcp: the flange position of the new pose).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 3]>,
    /// The change and its gain, in the technician's words.
    pub message: String,
}

/// A proposed change: the modified layout and how to say it.
struct Candidate {
    role: &'static str,
    index: Option<usize>,
    action: Action,
    figure: Figure,
    layout: Layout,
    target: Option<Point3<f64>>,
    what: String,
}

/// The guidance for a layout whose covariance at noise `sigma` is `now`.
pub fn advise(layout: &Layout, now: &Covariance) -> Vec<Guidance> {
    let mut out: Vec<Guidance> = candidates(layout, &now.estimate)
        .into_iter()
        .filter_map(|c| {
            let before = c.figure.of(now);
            let after = c.figure.of(&covariance(&c.layout, now.sigma).ok()?);
            let factor = before / after;
            (factor.is_finite() && factor >= GUIDANCE_MIN_GAIN).then(|| {
                let (name, unit) = c.figure.words();
                Guidance {
                    role: c.role.to_string(),
                    index: c.index,
                    action: c.action,
                    figure: c.figure,
                    now: before,
                    after,
                    factor,
                    target: c.target.map(|p| [p.x, p.y, p.z]),
                    message: format!(
                        "{}: the {name} would be {factor:.1}x smaller ({before:.3}{unit} → \
                         {after:.3}{unit}, 95%)",
                        c.what
                    ),
                }
            })
        })
        .collect();
    out.sort_by(|a, b| b.factor.total_cmp(&a.factor));
    // One piece per touch: the best.
    let mut seen: Vec<(String, Option<usize>)> = Vec::new();
    out.retain(|g| {
        let key = (g.role.clone(), g.index);
        let fresh = !seen.contains(&key);
        seen.push(key);
        fresh
    });
    out.truncate(MAX_GUIDANCE);
    out
}

/// The largest distance between two touches, mm.
fn extent(points: &[Point3<f64>]) -> f64 {
    let mut d = 0.0f64;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            d = d.max((a - b).norm());
        }
    }
    d
}

/// The distance to move a touch to: the layout's extent when that is well beyond it, or
/// twice the distance now for a touch closer than twice the shortest good lever; `None`
/// when the touch is already far enough.
fn reach(now: f64, extent: f64) -> Option<f64> {
    if extent >= 1.5 * now {
        Some(extent.max(2.0 * now))
    } else if now < 2.0 * MIN_LEVER_MM {
        Some(2.0 * now)
    } else {
        None
    }
}

/// A number with `decimals` digits, never `-0`.
fn number(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

fn xyz(p: &Point3<f64>) -> String {
    format!(
        "[{}, {}, {}]",
        number(p.x, 0),
        number(p.y, 0),
        number(p.z, 0)
    )
}

fn candidates(layout: &Layout, estimate: &Estimate) -> Vec<Candidate> {
    let e = extent(&layout.points());
    match (layout.method, estimate) {
        (Method::ThreePoint | Method::FourPoint, Estimate::Frame(frame)) => axes(layout, frame, e),
        (Method::OrthogonalPlanes, Estimate::Frame(frame)) => faces(layout, frame, e),
        (Method::CircleDatum, Estimate::Frame(frame)) => circle(layout, frame, e),
        (Method::BestFit, Estimate::Frame(frame)) => best_fit(layout, frame, e),
        (
            Method::Tcp,
            Estimate::Tool {
                offset,
                fixed_point,
            },
        ) => tcp(layout, offset, fixed_point),
        _ => Vec::new(),
    }
}

/// The index of the touch of `points` with the smallest `key`.
fn nearest(points: &[Point3<f64>], key: impl Fn(&Point3<f64>) -> f64) -> Option<usize> {
    (0..points.len()).min_by(|&a, &b| key(&points[a]).total_cmp(&key(&points[b])))
}

/// A move of the touch `index` of `role` to `to`.
fn moved(
    layout: &Layout,
    role: &'static str,
    index: usize,
    to: Point3<f64>,
    figure: Figure,
    what: String,
) -> Option<Candidate> {
    let k = layout.position(role, index)?;
    Some(Candidate {
        role,
        index: Some(index),
        action: Action::Move,
        figure,
        layout: layout.moved(k, to),
        target: Some(to),
        what,
    })
}

/// Touching the first touch of `role` again.
fn repeat(layout: &Layout, role: &'static str) -> Option<Candidate> {
    let points = layout.role(role);
    let at = centroid(points);
    (!points.is_empty()).then(|| Candidate {
        role,
        index: None,
        action: Action::Repeat,
        figure: Figure::Origin,
        layout: layout.added(role, at),
        target: Some(at),
        what: format!(
            "touch {role} once more (the mean of {} touches)",
            points.len() + 1
        ),
    })
}

/// Three-point and four-point: the X point farther along X, the XY point farther from the
/// axis, the origin touched again.
fn axes(layout: &Layout, frame: &Isometry3<f64>, e: f64) -> Vec<Candidate> {
    let anchor_role = if layout.method == Method::FourPoint {
        "orient_origin"
    } else {
        "origin"
    };
    let a = centroid(layout.role(anchor_role));
    let x = frame.rotation * Vector3::x();
    let y = frame.rotation * Vector3::y();
    let mut out = Vec::new();
    let xs = layout.role("x_axis");
    if let Some(i) = nearest(xs, |p| (p - a).dot(&x)) {
        let d = (xs[i] - a).dot(&x);
        let to_d = reach(d, e);
        out.extend(to_d.and_then(|to_d| {
            let to = xs[i] + x * (to_d - d);
            moved(
                layout,
                "x_axis",
                i,
                to,
                Figure::Angle,
                format!(
                    "touch x_axis[{i}] farther from {anchor_role} along +X: now {d:.0} mm, at \
                 {to_d:.0} mm (about {})",
                    xyz(&to)
                ),
            )
        }));
    }
    let ys = layout.role("xy_plane");
    if let Some(i) = nearest(ys, |p| {
        perpendicular(&(p - a), &Unit::new_unchecked(x)).norm()
    }) {
        let off = perpendicular(&(ys[i] - a), &Unit::new_unchecked(x));
        let d = off.norm();
        out.extend(reach(d, e).and_then(|to_d| {
            let to = ys[i] + y * (to_d - d);
            moved(
                layout,
                "xy_plane",
                i,
                to,
                Figure::Angle,
                format!(
                    "touch xy_plane[{i}] farther from the X axis on the +Y side: now {d:.0} mm, at \
                 {to_d:.0} mm (about {})",
                    xyz(&to)
                ),
            )
        }));
    }
    out.extend(repeat(layout, "origin"));
    out
}

/// The touch of `points` (frame coordinates `l`) least spread along `dir` moved to the far
/// side of their centre, so that they span `reach` along it.
fn spread(
    layout: &Layout,
    role: &'static str,
    dir: &Vector3<f64>,
    e: f64,
    what: &str,
) -> Option<Candidate> {
    let points = layout.role(role);
    if points.len() < 2 {
        return None;
    }
    let c = centroid(points);
    let along = |p: &Point3<f64>| (p - c).dot(dir);
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(along(p)), hi.max(along(p)))
        });
    let span = hi - lo;
    let i = nearest(points, |p| along(p).abs())?;
    let side = if along(&points[i]) < 0.0 { -1.0 } else { 1.0 };
    let to_span = reach(span, e)?;
    let to = points[i] + dir * (side * to_span / 2.0 - along(&points[i]));
    moved(
        layout,
        role,
        i,
        to,
        Figure::Angle,
        format!(
            "spread the {role} touches {what}: move {role}[{i}] to about {} so that they span \
             {to_span:.0} mm (now {span:.0} mm)",
            xyz(&to)
        ),
    )
}

/// 3-2-1: the first face spread along its narrowest direction, the second along the face.
fn faces(layout: &Layout, frame: &Isometry3<f64>, e: f64) -> Vec<Candidate> {
    let r = frame.rotation;
    let mut out = Vec::new();
    // The narrowest in-plane direction of plane_1 (the plane z = 0 of the frame).
    let points = layout.role("plane_1");
    let c = centroid(points);
    let mut scatter = Matrix2::zeros();
    for p in points {
        let l = r.inverse() * (p - c);
        let v = Vector2::new(l.x, l.y);
        scatter += v * v.transpose();
    }
    let eigen = scatter.symmetric_eigen();
    let k = eigen.eigenvalues.imin();
    let w = eigen.eigenvectors.column(k);
    let narrow = r * Vector3::new(w[0], w[1], 0.0);
    out.extend(spread(
        layout,
        "plane_1",
        &narrow,
        e,
        "across their narrowest direction",
    ));
    out.extend(spread(
        layout,
        "plane_2",
        &(r * Vector3::y()),
        e,
        "along the face",
    ));
    out.extend(repeat(layout, "plane_3"));
    out
}

/// Circle datum: a circle touch moved into the largest gap, one added there, the feature
/// farther from the centre.
fn circle(layout: &Layout, frame: &Isometry3<f64>, e: f64) -> Vec<Candidate> {
    let mut out = Vec::new();
    let centre = Point3::from(frame.translation.vector);
    let (x, y, z) = (
        frame.rotation * Vector3::x(),
        frame.rotation * Vector3::y(),
        frame.rotation * Vector3::z(),
    );
    let points = layout.role("circle");
    let mut angles: Vec<(f64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| ((p - centre).dot(&y).atan2((p - centre).dot(&x)), i))
        .collect();
    angles.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let (Some(first), Some(last)) = (angles.first(), angles.last()) {
        let mut gap = (std::f64::consts::TAU - (last.0 - first.0), last.0);
        for w in angles.windows(2) {
            if w[1].0 - w[0].0 > gap.0 {
                gap = (w[1].0 - w[0].0, w[0].0);
            }
        }
        let middle = gap.1 + gap.0 / 2.0;
        let radius = points
            .iter()
            .map(|p| perpendicular(&(p - centre), &Unit::new_unchecked(z)).norm())
            .sum::<f64>()
            / points.len() as f64;
        let at = centre + (x * middle.cos() + y * middle.sin()) * radius;
        let gap_deg = gap.0.to_degrees();
        out.push(Candidate {
            role: "circle",
            index: None,
            action: Action::Add,
            figure: Figure::Origin,
            layout: layout.added("circle", at),
            target: Some(at),
            what: format!(
                "add a circle touch in the middle of the largest gap ({gap_deg:.0}° wide), about {}",
                xyz(&at)
            ),
        });
        for &(_, i) in &angles {
            out.extend(moved(
                layout,
                "circle",
                i,
                at,
                Figure::Origin,
                format!(
                    "move circle[{i}] into the largest gap ({gap_deg:.0}° wide), about {}",
                    xyz(&at)
                ),
            ));
        }
    }
    if let Some(f) = layout.role("feature").first() {
        let d = perpendicular(&(f - centre), &Unit::new_unchecked(z)).norm();
        out.extend(reach(d, e).and_then(|to_d| {
            let to = f + x * (to_d - d);
            moved(
                layout,
                "feature",
                0,
                to,
                Figure::Angle,
                format!(
                    "touch a feature farther from the circle's centre along +X: now {d:.0} mm, at \
                 {to_d:.0} mm (about {})",
                    xyz(&to)
                ),
            )
        }));
    }
    out
}

/// Best-fit: a point added off the weakest rotation's axis.
fn best_fit(layout: &Layout, frame: &Isometry3<f64>, e: f64) -> Vec<Candidate> {
    let Ok(c) = covariance(layout, 1.0) else {
        return Vec::new();
    };
    let (_, w) = largest(&c.rotation());
    let delta = frame * layout.nominal_frame.inverse();
    let fitted: Vec<Point3<f64>> = layout.nominal.iter().map(|n| delta * n).collect();
    let centre = centroid(&fitted);
    // The directions across the weak axis, least spread first.
    let w = Unit::new_normalize(w);
    let a = Unit::new_normalize(w.cross(&if w.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    }));
    let b = w.cross(&a);
    let mut out = Vec::new();
    for step in 0..8 {
        let angle = step as f64 * std::f64::consts::PI / 8.0;
        let u = a.into_inner() * angle.cos() + b * angle.sin();
        let at = centre + u * (e / 2.0);
        let nominal = delta.inverse() * at;
        out.push(Candidate {
            role: "points",
            index: None,
            action: Action::Add,
            figure: Figure::Angle,
            layout: layout.added_pair(nominal, at),
            target: Some(at),
            what: format!(
                "add a point {:.0} mm from the points' centre, across the axis they turn most \
                 easily about: about {} (nominal {})",
                e / 2.0,
                xyz(&at),
                xyz(&nominal)
            ),
        });
    }
    out
}

/// TCP: one more pose, tilted about an axis across the offset's weakest direction, with
/// the tip on the fixed point.
fn tcp(layout: &Layout, offset: &Vector3<f64>, fixed_point: &Point3<f64>) -> Vec<Candidate> {
    let Ok(c) = covariance(layout, 1.0) else {
        return Vec::new();
    };
    let poses = layout.flange_poses();
    let Some(first) = poses.first() else {
        return Vec::new();
    };
    let (_, w) = largest(&c.position());
    let w = Unit::new_normalize(w);
    let a = Unit::new_normalize(w.cross(&if w.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    }));
    let b = Unit::new_normalize(w.cross(&a));
    let mut out = Vec::new();
    for axis in [a, b] {
        for sign in [1.0, -1.0] {
            let turn = Rotation3::from_axis_angle(&axis, sign * TCP_TILT_DEG.to_radians());
            let rotation = first.rotation * nalgebra::UnitQuaternion::from_rotation_matrix(&turn);
            let flange = fixed_point - rotation * offset;
            let pose = Isometry3::from_parts(Translation3::from(flange.coords), rotation);
            out.push(Candidate {
                role: "flange_poses",
                index: None,
                action: Action::Add,
                figure: Figure::ToolOffset,
                layout: layout.added_pose(&pose),
                target: Some(flange),
                what: format!(
                    "add a pose turned {:.0}° from flange_poses[0] about the flange axis [{}, {}, \
                     {}], tip on the fixed point",
                    sign * TCP_TILT_DEG,
                    number(axis.x, 2),
                    number(axis.y, 2),
                    number(axis.z, 2)
                ),
            });
        }
    }
    out
}
