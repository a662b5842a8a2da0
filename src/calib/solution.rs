//! The result of a calibration, as `solve --json` prints it (the result JSON of `design.md`).

use nalgebra::{Isometry3, Point3};
use serde::{Deserialize, Serialize};

use super::Method;
use crate::pose::{self, PoseError, VendorPoses};

/// A frame as a 4x4 row-major homogeneous matrix, translation in mm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// The matrix, row-major.
    pub matrix: [[f64; 4]; 4],
}

impl Frame {
    /// The frame of a pose.
    pub fn of(pose: &Isometry3<f64>) -> Self {
        Self {
            matrix: pose::matrix_rows(pose),
        }
    }

    /// The pose, checked to be a rigid transform; `what` names it in errors.
    pub fn isometry(&self, what: &str) -> Result<Isometry3<f64>, PoseError> {
        pose::isometry_from_rows(&self.matrix, what)
    }
}

/// A frame with its pose in every vendor format beside the matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VendorFrame {
    /// The matrix, row-major, mm.
    pub matrix: [[f64; 4]; 4],
    /// FANUC, KUKA, ABB, Yaskawa and UR forms of the same pose.
    #[serde(flatten)]
    pub vendors: VendorPoses,
}

impl VendorFrame {
    /// The frame of a pose, in every format.
    pub fn of(pose: &Isometry3<f64>) -> Self {
        Self {
            matrix: pose::matrix_rows(pose),
            vendors: VendorPoses::of(pose),
        }
    }

    /// The pose, checked to be a rigid transform; `what` names it in errors.
    pub fn isometry(&self, what: &str) -> Result<Isometry3<f64>, PoseError> {
        pose::isometry_from_rows(&self.matrix, what)
    }
}

/// How far one touch lies from the feature fitted through its role.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResidual {
    /// The role of the touch.
    pub role: String,
    /// The index of the touch inside its role.
    pub index: usize,
    /// The distance, mm.
    pub error: f64,
}

/// The residuals of a fit: per touch, and summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    /// Root mean square of the per-touch errors, mm.
    pub rms: f64,
    /// The largest per-touch error, mm.
    pub max: f64,
    /// The paper's sigma_D: the sample standard deviation of the per-touch errors, mm. A
    /// figure only: it is not what the fit minimises (a pure shift makes it zero).
    pub sigma_d: f64,
    /// Every touch with its error.
    pub per_point: Vec<PointResidual>,
}

impl Residuals {
    /// The summary of per-touch errors.
    pub fn of(per_point: Vec<PointResidual>) -> Self {
        let n = per_point.len();
        if n == 0 {
            return Self {
                rms: 0.0,
                max: 0.0,
                sigma_d: 0.0,
                per_point,
            };
        }
        let (sum, sum_sq, max) = per_point.iter().fold((0.0, 0.0, 0.0f64), |(s, q, m), r| {
            (s + r.error, q + r.error * r.error, m.max(r.error))
        });
        let mean = sum / n as f64;
        let sigma_d = if n < 2 {
            0.0
        } else {
            let var = per_point
                .iter()
                .map(|r| (r.error - mean).powi(2))
                .sum::<f64>()
                / (n - 1) as f64;
            var.sqrt()
        };
        Self {
            rms: (sum_sq / n as f64).sqrt(),
            max,
            sigma_d,
            per_point,
        }
    }

    /// The worst touch, if any.
    pub fn worst(&self) -> Option<&PointResidual> {
        self.per_point
            .iter()
            .max_by(|a, b| a.error.total_cmp(&b.error))
    }
}

/// A lever arm: the root-sum-square distance (mm) that divides touch error into angle error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lever {
    /// The role whose touches make the arm.
    pub role: String,
    /// What the arm sets (`X direction`, `Z (plane tilt)`, ...).
    pub sets: String,
    /// The arm, mm.
    pub mm: f64,
}

/// The flatness of a fitted plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneQuality {
    /// The role whose touches were fitted.
    pub role: String,
    /// The number of touches.
    pub points: usize,
    /// Peak-to-valley of the touches' distances from the plane, mm.
    pub flatness: f64,
}

/// The angle between two faces that should be orthogonal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaceAngle {
    /// The two roles.
    pub faces: [String; 2],
    /// The angle, degrees (90 is orthogonal).
    pub degrees: f64,
}

/// The figures of a fitted circle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CircleQuality {
    /// The fitted radius, mm.
    pub radius: f64,
    /// The nominal radius, when nominal points were given, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_radius: Option<f64>,
    /// The largest in-plane deviation of a touch from the radius, mm.
    pub roundness: f64,
    /// How much of the circle the touches cover, degrees.
    pub arc_deg: f64,
}

/// The quality figures of a result; which figures appear depends on the method.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// The geometry figure: how many degrees the frame can turn per mm of touch error
    /// (one over the shortest lever arm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_gain_deg_per_mm: Option<f64>,
    /// TCP: mm of tool-offset error per mm of touch error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_gain: Option<f64>,
    /// The lever arms behind the geometry figure.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub levers: Vec<Lever>,
    /// The flatness of each fitted plane.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub planes: Vec<PlaneQuality>,
    /// Angles between faces that should be orthogonal.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub face_angles: Vec<FaceAngle>,
    /// The fitted circle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circle: Option<CircleQuality>,
    /// TCP: the largest angle between two flange orientations, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_spread_deg: Option<f64>,
    /// How the axes were given their directions, in words.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub orientation: Vec<String>,
}

impl Quality {
    /// Sets the geometry figure from the lever arms.
    pub(crate) fn set_gain_from_levers(&mut self) {
        let shortest = self
            .levers
            .iter()
            .map(|l| l.mm)
            .fold(f64::INFINITY, f64::min);
        if shortest.is_finite() && shortest > 0.0 {
            self.angle_gain_deg_per_mm = Some((1.0 / shortest).to_degrees());
        }
    }
}

/// Something the technician should look at; when a touch is meant, it is named.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    /// The role concerned (none for warnings about the whole result).
    pub role: Option<String>,
    /// The touch concerned, when one is meant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub index: Option<usize>,
    /// What is weak and what to do.
    pub message: String,
}

impl Warning {
    /// A warning about a role, or about one of its touches.
    pub fn at(role: &str, index: Option<usize>, message: impl Into<String>) -> Self {
        Self {
            role: Some(role.to_string()),
            index,
            message: message.into(),
        }
    }

    /// A warning about the whole result.
    pub fn general(message: impl Into<String>) -> Self {
        Self {
            role: None,
            index: None,
            message: message.into(),
        }
    }
}

/// The result of a frame method (all but `tcp`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameSolution {
    /// The method.
    pub method: Method,
    /// `base_T_nominal`: the part frame as the simulation placed it.
    pub nominal_frame: Frame,
    /// `base_T_measured`: the part frame found on the real part, the user frame to upload.
    pub measured_frame: VendorFrame,
    /// `nominal_T_measured = inv(base_T_nominal) * base_T_measured` (the paper's eq. 1).
    pub correction: Frame,
    /// `delta = base_T_measured * inv(base_T_nominal)`: moves nominal points, in base
    /// coordinates, to where they really are.
    pub base_correction: Frame,
    /// How far each measured touch lies from the fitted features.
    pub residuals: Residuals,
    /// The quality figures.
    pub quality: Quality,
    /// What to look at, naming the touch to redo.
    pub warnings: Vec<Warning>,
}

/// The result of `tcp`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToolSolution {
    /// Always [`Method::Tcp`].
    pub method: Method,
    /// `flange_T_tcp`: the tool offset (orientation not taught: identity).
    pub tool: VendorFrame,
    /// The fixed point the tool touched, base coordinates, mm.
    pub fixed_point: [f64; 3],
    /// How far each pose puts the tool tip from the fixed point.
    pub residuals: Residuals,
    /// The quality figures.
    pub quality: Quality,
    /// What to look at, naming the pose to redo.
    pub warnings: Vec<Warning>,
}

/// The result of [`solve`](super::solve), serialised as the result JSON of `design.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
#[allow(clippy::large_enum_variant)] // one per solve: the size does not matter, the shape does
pub enum Solution {
    /// A part frame with its corrections.
    Frame(FrameSolution),
    /// A tool offset.
    Tool(ToolSolution),
}

impl Solution {
    /// The method that produced the result.
    pub fn method(&self) -> Method {
        match self {
            Solution::Frame(s) => s.method,
            Solution::Tool(s) => s.method,
        }
    }

    /// The frame result, unless this is a tool offset.
    pub fn frame(&self) -> Option<&FrameSolution> {
        match self {
            Solution::Frame(s) => Some(s),
            Solution::Tool(_) => None,
        }
    }

    /// The tool result of `tcp`.
    pub fn tool(&self) -> Option<&ToolSolution> {
        match self {
            Solution::Frame(_) => None,
            Solution::Tool(s) => Some(s),
        }
    }

    /// The residuals.
    pub fn residuals(&self) -> &Residuals {
        match self {
            Solution::Frame(s) => &s.residuals,
            Solution::Tool(s) => &s.residuals,
        }
    }

    /// The quality figures.
    pub fn quality(&self) -> &Quality {
        match self {
            Solution::Frame(s) => &s.quality,
            Solution::Tool(s) => &s.quality,
        }
    }

    /// The warnings.
    pub fn warnings(&self) -> &[Warning] {
        match self {
            Solution::Frame(s) => &s.warnings,
            Solution::Tool(s) => &s.warnings,
        }
    }
}

/// The fixed point as the result JSON writes it.
pub(crate) fn xyz(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}
