//! Joint axes, classified at load: rotations about and translations along `±X`, `±Y`, `±Z`
//! touch only what they move; any other direction takes the general formula.

use nalgebra::{Matrix3, Unit, Vector3};

use super::frame::Frame;

/// A joint axis in its joint frame, with fast paths for the coordinate axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Axis {
    /// `±X` (`negative` flips the sense).
    X { negative: bool },
    /// `±Y`.
    Y { negative: bool },
    /// `±Z`.
    Z { negative: bool },
    /// Any other unit vector.
    General(Unit<Vector3<f64>>),
}

impl Axis {
    /// Classifies a unit axis.
    pub fn classify(axis: Unit<Vector3<f64>>) -> Self {
        let v = axis.into_inner();
        let along = |i: usize| (0..3).all(|k| k == i || v[k] == 0.0) && v[i].abs() == 1.0;
        match (0..3).find(|&i| along(i)) {
            Some(0) => Axis::X {
                negative: v[0] < 0.0,
            },
            Some(1) => Axis::Y {
                negative: v[1] < 0.0,
            },
            Some(_) => Axis::Z {
                negative: v[2] < 0.0,
            },
            None => Axis::General(axis),
        }
    }

    /// The axis as a unit vector.
    pub fn vector(&self) -> Vector3<f64> {
        let signed = |negative: &bool, v: Vector3<f64>| if *negative { -v } else { v };
        match self {
            Axis::X { negative } => signed(negative, Vector3::x()),
            Axis::Y { negative } => signed(negative, Vector3::y()),
            Axis::Z { negative } => signed(negative, Vector3::z()),
            Axis::General(a) => a.into_inner(),
        }
    }

    /// `frame = frame · Rot(axis, angle)` given `(sin, cos)` of the angle: only the two
    /// columns that move are touched.
    #[inline(always)]
    pub fn rotate(&self, frame: &mut Frame, (s, c): (f64, f64)) {
        let r = &mut frame.rotation;
        // Rot about +i turns column j toward column k, (i, j, k) cyclic; a negative axis flips s.
        let mut turn = |j: usize, k: usize, s: f64| {
            let (cj, ck) = (r.column(j).into_owned(), r.column(k).into_owned());
            r.set_column(j, &(cj * c + ck * s));
            r.set_column(k, &(ck * c - cj * s));
        };
        let sign = |negative: &bool| if *negative { -s } else { s };
        match self {
            Axis::X { negative } => turn(1, 2, sign(negative)),
            Axis::Y { negative } => turn(2, 0, sign(negative)),
            Axis::Z { negative } => turn(0, 1, sign(negative)),
            Axis::General(a) => {
                // Rodrigues: c·I + s·[a]× + (1 − c)·a·aᵀ
                let a = a.into_inner();
                let rodrigues =
                    Matrix3::identity() * c + a.cross_matrix() * s + a * a.transpose() * (1.0 - c);
                *r *= rodrigues;
            }
        }
    }

    /// `frame = frame · Trans(axis · distance)`.
    #[inline(always)]
    pub fn translate(&self, frame: &mut Frame, distance: f64) {
        let r = &frame.rotation;
        let signed = |negative: &bool| if *negative { -distance } else { distance };
        frame.translation += match self {
            Axis::X { negative } => r.column(0) * signed(negative),
            Axis::Y { negative } => r.column(1) * signed(negative),
            Axis::Z { negative } => r.column(2) * signed(negative),
            Axis::General(a) => r * (a.into_inner() * distance),
        };
    }
}

#[cfg(test)]
#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
        (a - b).abs().max() < 1e-15
    }

    #[test]
    fn fast_rotations_match_rodrigues() {
        let start = Frame {
            rotation: Rotation3::from_euler_angles(0.3, -1.1, 2.0).into_inner(),
            translation: Vector3::new(1.0, 2.0, 3.0),
        };
        for v in [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::x(),
            -Vector3::y(),
            -Vector3::z(),
        ] {
            let axis = Axis::classify(Unit::new_normalize(v));
            assert!(!matches!(axis, Axis::General(_)), "{v:?} not classified");
            assert_eq!(axis.vector(), v);
            let mut f = start;
            axis.rotate(&mut f, 0.7f64.sin_cos());
            let expected = start.rotation
                * Rotation3::from_axis_angle(&Unit::new_normalize(v), 0.7).into_inner();
            assert!(close(&f.rotation, &expected), "{v:?}");
            let mut g = start;
            axis.translate(&mut g, 5.0);
            assert!(
                (g.translation - (start.translation + start.rotation * v * 5.0)).norm() < 1e-14
            );
        }
        assert!(matches!(
            Axis::classify(Unit::new_normalize(Vector3::new(0.0, 1.0, 1.0))),
            Axis::General(_)
        ));
    }
}
