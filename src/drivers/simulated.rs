//! The simulated controller: a URDF robot, a hidden real part, touches with noise; it serves a
//! real Modbus TCP server (tokio-modbus) on 127.0.0.1 with the cell's register map, so that a
//! demo or a recording drives the real protocol path.
//!
//! A touch of a nominal feature point `p` puts the TCP on the real point `delta · p` plus
//! Gaussian noise (the cell's `touch.noise_mm` per axis), the tool pointing down with a
//! seeded tilt, by inverse kinematics from the current joints; the joints are then written to
//! the registers in one moment. `delta` (the base correction) is the cell's hidden
//! `simulation.part_offset_xyzwpr`.

#![allow(non_snake_case)]

use std::net::SocketAddr;
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

use super::modbus::bank::RegisterBank;
use super::modbus::map::JointMap;
use super::modbus::serve::{PeerHandle, serve_tcp};
use super::modbus::{ModbusLink, transport::Transport};
use super::record::RecordLine;
use super::{ControllerLink, DriverError, TouchMarker};
use crate::cell::{Cell, DriverConfig};
use crate::kinematics::{IkOptions, Robot};
use crate::pose;

/// The roles of every method, in the order they are touched.
pub const METHODS: [(&str, &[&str]); 6] = [
    ("three-point", &["origin", "x_axis", "xy_plane"]),
    (
        "four-point",
        &["orient_origin", "x_axis", "xy_plane", "origin"],
    ),
    ("orthogonal-planes", &["plane_1", "plane_2", "plane_3"]),
    ("circle-datum", &["circle", "feature"]),
    ("best-fit", &["points"]),
    ("tcp", &["flange_poses"]),
];

/// How many flange poses a `tcp` recording touches its one fixed point with.
pub const TCP_POSES: usize = 5;

/// Milliseconds since 1970 of the first touch of a generated recording (2024-01-01 UTC):
/// recordings made by [`record_method`] carry these synthetic times so they are reproducible.
pub const RECORDING_EPOCH_MS: u64 = 1_704_067_200_000;

/// A simulated controller serving its joints over Modbus TCP on loopback.
pub struct SimulatedController {
    robot: Robot,
    flange_T_tcp: Isometry3<f64>,
    map: JointMap,
    bank: RegisterBank,
    peer: PeerHandle,
    delta: Isometry3<f64>,
    noise: Normal<f64>,
    rng: StdRng,
    q: Vec<f64>,
}

impl SimulatedController {
    /// Starts the controller of `cell` (a Modbus TCP cell with a `[simulation]` section) on a
    /// free port of 127.0.0.1.
    pub fn start(cell: &Cell) -> Result<Self, DriverError> {
        let (DriverConfig::ModbusTcp { unit, .. }, Some(map), Some(sim)) = (
            &cell.file.driver,
            cell.file.driver.register_map(),
            &cell.file.simulation,
        ) else {
            return Err(DriverError::config(
                "the simulated controller needs a modbus-tcp driver and a [simulation] section",
            ));
        };
        let noise = Normal::new(0.0, cell.file.touch.noise_mm.abs())
            .map_err(|e| DriverError::config(format!("touch.noise_mm: {e}")))?;
        let q: Vec<f64> = match &sim.home_deg {
            Some(home) => home.iter().map(|d| d.to_radians()).collect(),
            None => cell
                .robot
                .limits()
                .iter()
                .map(|l| {
                    if l.lower.is_finite() && l.upper.is_finite() {
                        0.5 * (l.lower + l.upper)
                    } else {
                        0.0
                    }
                })
                .collect(),
        };
        let bank = RegisterBank::default();
        bank.set_joints(&map.joints, &q)?;
        let loopback = SocketAddr::from(([127, 0, 0, 1], 0));
        let peer = serve_tcp(bank.clone(), *unit, loopback)
            .map_err(|e| DriverError::disconnected("127.0.0.1", e))?;
        Ok(Self {
            robot: cell.robot.clone(),
            flange_T_tcp: cell.flange_T_tcp,
            map: map.joints,
            bank,
            peer,
            delta: pose::from_fanuc(sim.part_offset_xyzwpr),
            noise,
            rng: StdRng::seed_from_u64(sim.seed),
            q,
        })
    }

    /// The loopback address the controller serves.
    pub fn address(&self) -> SocketAddr {
        self.peer
            .address
            .unwrap_or_else(|| SocketAddr::from(([127, 0, 0, 1], 0)))
    }

    /// The registers (to inspect uploads, or inject faults).
    pub fn bank(&self) -> &RegisterBank {
        &self.bank
    }

    /// The hidden base correction: real = `delta` · nominal.
    pub fn delta(&self) -> Isometry3<f64> {
        self.delta
    }

    /// The current joints, rad.
    pub fn joints(&self) -> &[f64] {
        &self.q
    }

    /// Moves the arm to `q` (rad), all joints in one moment.
    pub fn set_joints(&mut self, q: Vec<f64>) -> Result<(), DriverError> {
        self.bank.set_joints(&self.map, &q)?;
        self.q = q;
        Ok(())
    }

    /// Moves the TCP to `base_T_tcp` by inverse kinematics from the current joints.
    pub fn move_tcp(&mut self, base_T_tcp: &Isometry3<f64>) -> Result<(), DriverError> {
        let q = self
            .robot
            .inverse(
                base_T_tcp,
                &self.flange_T_tcp,
                &self.q,
                &IkOptions::default(),
            )
            .map_err(|e| {
                DriverError::protocol(format!("simulated arm cannot reach the touch: {e}"))
            })?;
        self.set_joints(q)
    }

    /// A tool orientation pointing down (TCP z along base -z), tilted up to `tilt_deg` in a
    /// random direction.
    fn downward(&mut self, tilt_deg: f64) -> UnitQuaternion<f64> {
        let azimuth = self.rng.random_range(0.0..std::f64::consts::TAU);
        let tilt = self.rng.random_range(0.0..tilt_deg.to_radians());
        let yaw = self.rng.random_range(-0.3..0.3);
        let axis = Vector3::new(azimuth.cos(), azimuth.sin(), 0.0);
        UnitQuaternion::from_scaled_axis(axis * tilt)
            * UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, yaw)
    }

    /// Touches the real point of nominal point `nominal` (with noise): returns the real point.
    pub fn touch(&mut self, nominal: &Point3<f64>) -> Result<Point3<f64>, DriverError> {
        let mut n = || self.noise.sample(&mut self.rng);
        let offset = Vector3::new(n(), n(), n());
        let real = self.delta * nominal + offset;
        let rotation = self.downward(10.0);
        self.move_tcp(&Isometry3::from_parts(
            Translation3::from(real.coords),
            rotation,
        ))?;
        Ok(real)
    }

    /// Touches the real point of `nominal` with the tool tilted by `tilt_deg` about a direction
    /// at `azimuth_deg` (for the `tcp` method: one point, many orientations).
    pub fn touch_tilted(
        &mut self,
        nominal: &Point3<f64>,
        tilt_deg: f64,
        azimuth_deg: f64,
    ) -> Result<(), DriverError> {
        let real = self.delta * nominal;
        let axis = Vector3::new(
            azimuth_deg.to_radians().cos(),
            azimuth_deg.to_radians().sin(),
            0.0,
        );
        let rotation = UnitQuaternion::from_scaled_axis(axis * tilt_deg.to_radians())
            * UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        self.move_tcp(&Isometry3::from_parts(
            Translation3::from(real.coords),
            rotation,
        ))
    }
}

/// One touch of a generated recording.
enum Touch {
    /// A feature point, tool about vertical.
    Point(Point3<f64>),
    /// One fixed point, the tool tilted (the `tcp` method).
    Tilted {
        point: Point3<f64>,
        tilt_deg: f64,
        azimuth_deg: f64,
    },
}

/// A recorded session of `method` on the simulated controller of `cell`: every touch of the
/// method's roles on the cell's nominal features, each read back through a Modbus TCP link
/// (the real protocol path), with synthetic times from [`RECORDING_EPOCH_MS`], 4 s apart.
pub fn record_method(cell: &Cell, method: &str) -> Result<Vec<RecordLine>, DriverError> {
    let roles = METHODS
        .iter()
        .find(|(m, _)| *m == method)
        .map(|(_, roles)| *roles)
        .ok_or_else(|| DriverError::config(format!("no such method {method:?}")))?;
    let mut sim = SimulatedController::start(cell)?;
    let (DriverConfig::ModbusTcp { unit, .. }, Some(map)) =
        (&cell.file.driver, cell.file.driver.register_map())
    else {
        return Err(DriverError::config("not a modbus-tcp cell"));
    };
    let transport = Transport::Tcp {
        address: sim.address(),
    };
    let mut link = ModbusLink::new(transport, *unit, map, Duration::from_secs(1))?;
    let mut lines = Vec::new();
    for role in roles {
        let points = cell.file.part.get(*role).ok_or_else(|| {
            DriverError::config(format!(
                "the cell's [part] has no {role:?} points for {method}"
            ))
        })?;
        let touches: Vec<Touch> = if *role == "flange_poses" {
            let p = Point3::from(points[0]);
            (0..TCP_POSES)
                .map(|k| Touch::Tilted {
                    point: p,
                    tilt_deg: if k == 0 {
                        0.0
                    } else {
                        25.0 + 5.0 * (k % 2) as f64
                    },
                    azimuth_deg: 360.0 * k as f64 / TCP_POSES as f64,
                })
                .collect()
        } else {
            points
                .iter()
                .map(|p| Touch::Point(Point3::from(*p)))
                .collect()
        };
        for (index, touch) in touches.iter().enumerate() {
            match touch {
                Touch::Point(p) => sim.touch(p).map(|_| ())?,
                Touch::Tilted {
                    point,
                    tilt_deg,
                    azimuth_deg,
                } => sim.touch_tilted(point, *tilt_deg, *azimuth_deg)?,
            }
            let snapshot = link.read_snapshot()?;
            let mut line = RecordLine::of(
                &snapshot,
                Some(TouchMarker {
                    role: role.to_string(),
                    index,
                }),
            );
            line.at_ms = RECORDING_EPOCH_MS + 4000 * lines.len() as u64;
            lines.push(line);
        }
    }
    Ok(lines)
}
