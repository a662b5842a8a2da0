//! The robot model: URDF forward kinematics from the base link to the tool tip.
