//! The written form of a corrected orientation that is nearest to the one in the file.
//!
//! A rotation has more than one set of numbers: Euler angles `(w, p, r)` and
//! `(w ± 180°, 180° − p, r ± 180°)`, any angle ± 360°, the free split of `w` and `r` at
//! `p = ±90°`; quaternions `q` and `−q`; rotation vectors `θ·k` and `(θ − 2π)·k`.
//! [`crate::pose`] gives one canonical form. A corrected program should read like the
//! original, and a correction followed by its inverse should give back the original numbers,
//! so each corrected orientation is written in the form nearest to the one it replaces.

use nalgebra::{Rotation3, Vector3};

use crate::pose;

/// Distance within which an angle counts as ±180° (degrees).
const HALF_TURN_TOLERANCE: f64 = 1e-9;

/// Below this `cos(p)` the angles are at gimbal lock and the split of `w` and `r` is free.
const GIMBAL_LOCK_COS: f64 = 1e-10;

/// `a` wrapped into `[-180, 180)` degrees.
#[inline]
fn wrap(a: f64) -> f64 {
    if (-180.0..180.0).contains(&a) {
        a
    } else if (-540.0..-180.0).contains(&a) {
        a + 360.0
    } else if (180.0..540.0).contains(&a) {
        a - 360.0
    } else {
        (a + 180.0).rem_euclid(360.0) - 180.0
    }
}

/// `a − b` in degrees, wrapped into `[-180, 180)`.
fn angle_difference(a: f64, b: f64) -> f64 {
    wrap(a - b)
}

/// `a` wrapped into `(-180, 180]`, written `-180` rather than `180` when `reference` is negative.
fn wrap_toward(a: f64, reference: f64) -> f64 {
    let wrapped = -wrap(-a);
    if (wrapped.abs() - 180.0).abs() < HALF_TURN_TOLERANCE {
        if reference < 0.0 { -180.0 } else { 180.0 }
    } else {
        wrapped
    }
}

/// Fixed-axis angles `[w, p, r]` (degrees, `R = Rz(r)·Ry(p)·Rx(w)`) of `rotation`, in the
/// form nearest to `reference` (also `[w, p, r]`), every angle within ±180°.
pub fn nearest_zyx(rotation: &Rotation3<f64>, reference: [f64; 3]) -> [f64; 3] {
    let (w, p, r) = pose::zyx_angles(rotation);
    let [w, p, r] = [w.to_degrees(), p.to_degrees(), r.to_degrees()];
    let m = rotation.matrix();
    let cos_pitch = (m[(0, 0)] * m[(0, 0)] + m[(1, 0)] * m[(1, 0)]).sqrt();
    let candidates = if cos_pitch < GIMBAL_LOCK_COS {
        // Keep the reference's r; w takes the rest of the rotation about the vertical.
        let yaw = reference[2].to_radians();
        let rest = Rotation3::from_axis_angle(&Vector3::z_axis(), -yaw) * rotation;
        let m = rest.matrix();
        let roll = (-m[(1, 2)]).atan2(m[(1, 1)]).to_degrees();
        [[roll, p, reference[2]], [roll, p, reference[2]]]
    } else {
        [[w, p, r], [w + 180.0, 180.0 - p, r + 180.0]]
    };
    let distance = |c: &[f64; 3]| -> f64 {
        (0..3)
            .map(|i| angle_difference(c[i], reference[i]).powi(2))
            .sum()
    };
    let best = if distance(&candidates[1]) < distance(&candidates[0]) {
        candidates[1]
    } else {
        candidates[0]
    };
    std::array::from_fn(|i| wrap_toward(best[i], reference[i]))
}

/// `q` or `−q`, whichever is nearer to `reference` (`[q1, q2, q3, q4]`, `q1 = w`).
pub fn nearest_quaternion(q: [f64; 4], reference: [f64; 4]) -> [f64; 4] {
    let dot: f64 = (0..4).map(|i| q[i] * reference[i]).sum();
    if dot < 0.0 { q.map(|c| -c) } else { q }
}

/// The rotation vector `rv = θ·k` or `(θ − 2π)·k`, whichever is nearer to `reference`.
pub fn nearest_rotation_vector(rv: [f64; 3], reference: [f64; 3]) -> [f64; 3] {
    let v = Vector3::from(rv);
    let theta = v.norm();
    if theta < 1e-12 {
        return rv;
    }
    let other = v * ((theta - std::f64::consts::TAU) / theta);
    let r = Vector3::from(reference);
    if (other - r).norm() < (v - r).norm() {
        other.into()
    } else {
        rv
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn rotation(wpr: [f64; 3]) -> Rotation3<f64> {
        pose::from_zyx_angles(
            wpr[0].to_radians(),
            wpr[1].to_radians(),
            wpr[2].to_radians(),
        )
    }

    #[test]
    fn keeps_the_files_form_of_the_same_rotation() {
        // A half turn is written as the file wrote it, -180 or 180.
        let r = rotation([-180.0, 0.0, 90.0]);
        assert_eq!(nearest_zyx(&r, [-180.0, 0.0, 90.0]), [-180.0, 0.0, 90.0]);
        let got = nearest_zyx(&r, [180.0, 0.0, 90.0]);
        assert!((got[0] - 180.0).abs() < 1e-9, "{got:?}");
        // The second solution with p beyond 90 degrees stays when the file used it.
        let got = nearest_zyx(&rotation([10.0, 100.0, 20.0]), [10.0, 100.0, 20.0]);
        assert!((got[1] - 100.0).abs() < 1e-9, "{got:?}");
        // At gimbal lock the file's r stays.
        let got = nearest_zyx(&rotation([30.0, 90.0, 40.0]), [30.0, 90.0, 40.0]);
        assert!(
            (got[0] - 30.0).abs() < 1e-9 && (got[2] - 40.0).abs() < 1e-9,
            "{got:?}"
        );
        let got = nearest_zyx(&rotation([30.0, -90.0, 40.0]), [30.0, -90.0, 40.0]);
        assert!(
            (got[0] - 30.0).abs() < 1e-9 && (got[2] - 40.0).abs() < 1e-9,
            "{got:?}"
        );
    }

    #[test]
    fn quaternion_and_rotation_vector_signs_follow_the_file() {
        assert_eq!(
            nearest_quaternion([0.0, 1.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]),
            [-0.0, -1.0, -0.0, -0.0]
        );
        let pi = std::f64::consts::PI;
        let got = nearest_rotation_vector([0.0, pi - 0.01, 0.0], [0.0, -pi + 0.02, 0.0]);
        assert!((got[1] + pi + 0.01).abs() < 1e-12, "{got:?}");
    }

    proptest! {
        #[test]
        fn the_nearest_form_is_the_same_rotation(
            w in -180.0f64..180.0, p in -180.0f64..180.0, r in -180.0f64..180.0,
            rw in -180.0f64..180.0, rp in -180.0f64..180.0, rr in -180.0f64..180.0,
        ) {
            let rot = rotation([w, p, r]);
            let got = nearest_zyx(&rot, [rw, rp, rr]);
            prop_assert!(got.iter().all(|a| a.abs() <= 180.0));
            prop_assert!((rotation(got).matrix() - rot.matrix()).abs().max() < 1e-12);
        }

        #[test]
        fn at_gimbal_lock_too(w in -180.0f64..180.0, sign in prop::bool::ANY, r in -180.0f64..180.0, rr in -180.0f64..180.0) {
            let p = if sign { 90.0 } else { -90.0 };
            let rot = rotation([w, p, r]);
            let got = nearest_zyx(&rot, [0.0, p, rr]);
            prop_assert!((rotation(got).matrix() - rot.matrix()).abs().max() < 1e-12);
        }

        #[test]
        fn the_nearest_rotation_vector_is_the_same_rotation(
            x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0, rx in -3.0f64..3.0,
        ) {
            let got = nearest_rotation_vector([x, y, z], [rx, -rx, 0.5]);
            let a = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(x, y, z));
            let b = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::from(got));
            prop_assert!(a.angle_to(&b) < 1e-9);
        }
    }
}
