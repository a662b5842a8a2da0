//! The Cramér-Rao bound of a layout: the smallest covariance of the measured frame that any
//! unbiased estimator can reach from these touches, with independent Gaussian noise σ on
//! every coordinate.
//!
//! **The point model.** Each touch is a point of its feature, in frame coordinates `l`,
//! placed in base coordinates by the frame: `p = o + R l(ν) + noise`. The feature says which
//! parameters `ν` the touch has besides the frame (nuisances): none for a repeated point,
//! its position along a line, its two coordinates in a plane, its angle on a circle (and the
//! circle's radius, shared by all circle touches), the four-point orient origin `Q` (shared
//! by the orient, X and XY touches). With the error vector of
//! [`uncertainty`](super::uncertainty), the derivative of touch `i` is
//! `∂p/∂(d, r) = [I, -[R l]×]` and `∂p/∂ν = R ∂l/∂ν`. Stacking them into `G` (3n rows,
//! 6 + K columns), the Fisher information is `GᵀG / σ²` and the bound is the frame block of
//! its inverse, `σ² [(GᵀG)⁻¹]_frame` (the nuisances eliminated by the Schur complement).
//!
//! | method | touch | `l(ν)` | nuisances |
//! |---|---|---|---|
//! | three-point | origin / x_axis / xy_plane | `0` / `(s, 0, 0)` / `(a, b, 0)` | — / s / a, b |
//! | four-point | orient_origin / x_axis / xy_plane / origin | `Q` / `Q + (s,0,0)` / `Q + (a,b,0)` / `0` | Q shared |
//! | orthogonal-planes | plane_1 / plane_2 / plane_3 | `(a,b,0)` / `(0,a,b)` / `(a,0,b)` | a, b |
//! | circle-datum | circle / feature | `r (cos α, sin α, 0)` / `(a, 0, b)` | α, r shared / a, b |
//! | best-fit | points | the nominal point in part coordinates | — |
//! | tcp | flange_poses | `p = P - R t`: parameters `(t, P)` | — |
//!
//! For a minimal set (as many unknowns as coordinates) the bound equals the propagation of
//! the closed form; best-fit and tcp, linear least squares, reach it; the staged fits of
//! the pendant methods with extra touches may stay above it (see `BENCHMARKS.md`).

use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix6, Point3, Vector3};

use super::Method;
use super::geometry::centroid;
use super::layout::{Estimate, Layout};
use super::uncertainty::{Linear, point_jacobian};

/// The derivative of one touch: its feature point (frame coordinates) and the columns of
/// its nuisances: (column in the nuisance vector, `∂l/∂ν`).
struct Row {
    l: Vector3<f64>,
    nuisances: Vec<(usize, Vector3<f64>)>,
}

/// The Cramér-Rao bound of `layout` about `estimate` (the true frame, for a bound at the
/// truth) at noise `sigma`; `None` when the layout does not fix the frame.
pub fn bound(layout: &Layout, estimate: &Estimate, sigma: f64) -> Option<Matrix6<f64>> {
    if matches!(layout.method, Method::BestFit | Method::Tcp) {
        return Linear::of(layout, estimate).map(|l| l.inverse * (sigma * sigma));
    }
    let frame = estimate.frame()?;
    let (rows, k) = rows(layout, &frame);
    let r = frame.rotation.to_rotation_matrix().into_inner();
    let mut g = DMatrix::zeros(3 * rows.len(), 6 + k);
    for (i, row) in rows.iter().enumerate() {
        let q = r * row.l;
        g.view_mut((3 * i, 0), (3, 6))
            .copy_from(&point_jacobian(&q));
        for (col, dl) in &row.nuisances {
            let mut block = g.view_mut((3 * i, 6 + col), (3, 1));
            block += r * dl;
        }
    }
    let inverse = (g.transpose() * g).try_inverse()?;
    let block = inverse.view((0, 0), (6, 6)).into_owned();
    Some(Matrix6::from_iterator(block.iter().copied()) * (sigma * sigma))
}

/// The rows of a frame method's touches, and the number of nuisances.
fn rows(layout: &Layout, frame: &Isometry3<f64>) -> (Vec<Row>, usize) {
    let inverse = frame.inverse();
    let local = |p: &Point3<f64>| (inverse * p).coords;
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut k = 0;
    let mut fresh = |n: usize| {
        let first = k;
        k += n;
        first
    };
    let mut rows = Vec::new();
    // Shared nuisances first: four-point's Q, circle-datum's radius.
    let q = if layout.method == Method::FourPoint {
        let at = fresh(3);
        Some((at, local(&centroid(layout.role("orient_origin")))))
    } else {
        None
    };
    let radius = (layout.method == Method::CircleDatum).then(|| {
        let points = layout.role("circle");
        let r =
            points.iter().map(|p| local(p).xy().norm()).sum::<f64>() / points.len().max(1) as f64;
        (fresh(1), r)
    });
    let q_cols = |at: usize| vec![(at, ex), (at + 1, ey), (at + 2, ez)];
    for role in &layout.roles {
        for p in &role.points {
            let l = local(p);
            let row = match (layout.method, role.role) {
                (Method::ThreePoint, "x_axis") => Row {
                    l: Vector3::new(l.x, 0.0, 0.0),
                    nuisances: vec![(fresh(1), ex)],
                },
                (Method::ThreePoint, "xy_plane") => {
                    let at = fresh(2);
                    Row {
                        l: Vector3::new(l.x, l.y, 0.0),
                        nuisances: vec![(at, ex), (at + 1, ey)],
                    }
                }
                (Method::FourPoint, "orient_origin" | "x_axis" | "xy_plane") => {
                    let (at, qv) = q.unwrap_or((0, Vector3::zeros()));
                    let mut nuisances = q_cols(at);
                    let d = l - qv;
                    let l = match role.role {
                        "x_axis" => {
                            nuisances.push((fresh(1), ex));
                            qv + Vector3::new(d.x, 0.0, 0.0)
                        }
                        "xy_plane" => {
                            let c = fresh(2);
                            nuisances.push((c, ex));
                            nuisances.push((c + 1, ey));
                            qv + Vector3::new(d.x, d.y, 0.0)
                        }
                        _ => qv,
                    };
                    Row { l, nuisances }
                }
                (Method::ThreePoint | Method::FourPoint, _) => Row {
                    l: Vector3::zeros(),
                    nuisances: Vec::new(),
                },
                (Method::OrthogonalPlanes, face) => {
                    let (l, a, b) = match face {
                        "plane_1" => (Vector3::new(l.x, l.y, 0.0), ex, ey),
                        "plane_2" => (Vector3::new(0.0, l.y, l.z), ey, ez),
                        _ => (Vector3::new(l.x, 0.0, l.z), ex, ez),
                    };
                    let at = fresh(2);
                    Row {
                        l,
                        nuisances: vec![(at, a), (at + 1, b)],
                    }
                }
                (Method::CircleDatum, "circle") => {
                    let (r_col, r) = radius.unwrap_or((0, 0.0));
                    let alpha = l.y.atan2(l.x);
                    let radial = Vector3::new(alpha.cos(), alpha.sin(), 0.0);
                    let tangent = Vector3::new(-alpha.sin(), alpha.cos(), 0.0) * r;
                    Row {
                        l: radial * r,
                        nuisances: vec![(fresh(1), tangent), (r_col, radial)],
                    }
                }
                (Method::CircleDatum, _) => {
                    let at = fresh(2);
                    Row {
                        l: Vector3::new(l.x, 0.0, l.z),
                        nuisances: vec![(at, ex), (at + 1, ez)],
                    }
                }
                (Method::BestFit | Method::Tcp, _) => Row {
                    l,
                    nuisances: Vec::new(),
                },
            };
            rows.push(row);
        }
    }
    (rows, k)
}

/// The root of the trace of a 3x3 block: the RMS length of that part of the error.
pub fn rms(c: &Matrix3<f64>) -> f64 {
    c.trace().max(0.0).sqrt()
}
