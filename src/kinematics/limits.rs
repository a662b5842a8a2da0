//! Joint kinds and limits, in internal units (radians and mm) with degree/mm views.

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about its axis, between limits (radians inside, degrees outside).
    Revolute,
    /// Rotation about its axis without limits.
    Continuous,
    /// Translation along its axis, between limits (mm).
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints.
    pub fn is_rotation(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }

    /// From an internal value (rad or mm) to the boundary unit (degrees or mm).
    pub fn to_display(self, value: f64) -> f64 {
        if self.is_rotation() {
            value.to_degrees()
        } else {
            value
        }
    }

    /// From the boundary unit (degrees or mm) to an internal value (rad or mm).
    pub fn from_display(self, value: f64) -> f64 {
        if self.is_rotation() {
            value.to_radians()
        } else {
            value
        }
    }

    /// The boundary unit as shown after a number: `°` or ` mm`.
    pub fn unit(self) -> &'static str {
        if self.is_rotation() { "°" } else { " mm" }
    }
}

/// One joint of the joint vector: its name, kind and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimit {
    /// The URDF joint name.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Lower limit in rad (revolute) or mm (prismatic); `-inf` for continuous joints.
    pub lower: f64,
    /// Upper limit in rad (revolute) or mm (prismatic); `+inf` for continuous joints.
    pub upper: f64,
}

/// Slack accepted beyond a limit, in rad or mm: values that sit on a limit and went through a
/// degree/radian round trip are not refused.
pub const LIMIT_SLACK: f64 = 1e-9;

impl JointLimit {
    /// True if `value` (rad or mm) is inside the limits (with [`LIMIT_SLACK`]).
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower - LIMIT_SLACK && value <= self.upper + LIMIT_SLACK
    }

    /// `value` moved inside the limits.
    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.lower, self.upper)
    }

    /// The limits in the boundary unit (degrees or mm).
    pub fn display_range(&self) -> (f64, f64) {
        (
            self.kind.to_display(self.lower),
            self.kind.to_display(self.upper),
        )
    }
}
