//! The robot model against independent references: Pinocchio's poses of real URDF robots
//! (`config/robots/fk_reference.json`), a hand-written URDF with every joint type checked
//! against explicit matrix products, the Jacobian against finite differences, the IK on random
//! reachable and unreachable poses, and bad input.

#![allow(non_snake_case)]

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Matrix4, Vector3};
use teach_station::kinematics::{ChainSpec, Robot};

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("config/robots")
}

/// Rotation angle between two rotation matrices, exact for small angles
/// (`‖Ra − Rb‖_F = 2√2·sin(θ/2)`).
fn rotation_distance(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    2.0 * ((a - b).norm() / (2.0 * 2f64.sqrt())).min(1.0).asin()
}

fn rotation(m: &Matrix4<f64>) -> Matrix3<f64> {
    m.fixed_view::<3, 3>(0, 0).into_owned()
}

fn position(m: &Matrix4<f64>) -> Vector3<f64> {
    m.fixed_view::<3, 1>(0, 3).into_owned()
}

mod reference {
    use super::*;
    use serde_json::Value;

    fn matrix(v: &Value) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        for r in 0..4 {
            for c in 0..4 {
                m[(r, c)] = v[r][c].as_f64().unwrap();
            }
        }
        m
    }

    fn names(v: &Value) -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap().to_string())
            .collect()
    }

    /// Every robot, every joint vector: the tip pose to 1e-9 m and 1e-9 rad, with the default
    /// chain and with base and tip named.
    #[test]
    fn every_robot_matches_pinocchio() {
        let text = std::fs::read_to_string(robots_dir().join("fk_reference.json")).unwrap();
        let reference: Value = serde_json::from_str(&text).unwrap();
        let robots = reference["robots"].as_object().unwrap();
        assert_eq!(robots.len(), 9);
        let mut worst = (0.0f64, 0.0f64);
        for (key, r) in robots {
            let file = robots_dir().join(r["file"].as_str().unwrap());
            let root = r["root_link"].as_str().unwrap();
            let tip = r["tip_link"].as_str().unwrap();
            let default = Robot::from_urdf_file(&file, ChainSpec::default()).unwrap();
            assert_eq!(default.base_link(), root, "{key}: default base");
            assert_eq!(default.tip_link(), tip, "{key}: default tip");
            let spec = ChainSpec {
                base: Some(root.to_string()),
                tip: Some(tip.to_string()),
            };
            let robot = Robot::from_urdf_file(&file, spec).unwrap();
            let all_names = names(&r["joint_names"]);
            let chain_names = robot.joint_names();
            assert!(chain_names.len() >= 6, "{key}: {chain_names:?}");
            for (case, fk) in r["fk"].as_object().unwrap() {
                let all_q: Vec<f64> = fk["q"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let q: Vec<f64> = chain_names
                    .iter()
                    .map(|n| all_q[all_names.iter().position(|a| a == n).unwrap()])
                    .collect();
                let expected = matrix(&fk["T_root_tip"]);
                for model in [&default, &robot] {
                    let got = model.base_T_flange_unchecked(&q).to_homogeneous();
                    let dp = (position(&got) / 1000.0 - position(&expected)).norm();
                    let dr = rotation_distance(&rotation(&got), &rotation(&expected));
                    assert!(
                        dp <= 1e-9 && dr <= 1e-9,
                        "{key} {case}: {dp:e} m, {dr:e} rad"
                    );
                    worst = (worst.0.max(dp), worst.1.max(dr));
                }
            }
        }
        eprintln!(
            "worst deviation from Pinocchio: {:e} m, {:e} rad",
            worst.0, worst.1
        );
    }
}
