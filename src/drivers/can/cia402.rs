//! CiA 402 drives over CANopen (CiA 301): the position actual value 0x6064 by expedited SDO
//! upload (`0x600+node` request, `0x580+node` reply, abort codes), or from a TPDO after a SYNC;
//! and the scaling from drive counts to a joint angle.

use serde::{Deserialize, Serialize};

use super::CanFrame;
use crate::drivers::DriverError;

/// The position actual value of a CiA 402 drive.
pub const POSITION_ACTUAL_VALUE: (u16, u8) = (0x6064, 0);
/// The COB-ID of SYNC.
pub const SYNC_ID: u16 = 0x080;
/// The COB-ID base of TPDO1 (`0x180 + node`).
pub const TPDO1_BASE: u16 = 0x180;

/// The SDO upload request for `index:subindex` to `node`.
pub fn sdo_upload_request(node: u8, index: u16, subindex: u8) -> CanFrame {
    let [lo, hi] = index.to_le_bytes();
    CanFrame {
        id: 0x600 + u16::from(node),
        data: vec![0x40, lo, hi, subindex, 0, 0, 0, 0],
    }
}

/// The expedited SDO upload reply carrying `value` (4 bytes) from `node`.
pub fn sdo_upload_reply(node: u8, index: u16, subindex: u8, value: i32) -> CanFrame {
    let [lo, hi] = index.to_le_bytes();
    let mut data = vec![0x43, lo, hi, subindex];
    data.extend(value.to_le_bytes());
    CanFrame {
        id: 0x580 + u16::from(node),
        data,
    }
}

/// The SDO abort frame from `node` with abort code `code`.
pub fn sdo_abort(node: u8, index: u16, subindex: u8, code: u32) -> CanFrame {
    let [lo, hi] = index.to_le_bytes();
    let mut data = vec![0x80, lo, hi, subindex];
    data.extend(code.to_le_bytes());
    CanFrame {
        id: 0x580 + u16::from(node),
        data,
    }
}

/// What a CiA 301 SDO abort code means.
pub fn abort_meaning(code: u32) -> &'static str {
    match code {
        0x0503_0000 => "toggle bit not alternated",
        0x0504_0000 => "SDO protocol timed out",
        0x0504_0001 => "client/server command specifier not valid or unknown",
        0x0601_0000 => "unsupported access to an object",
        0x0601_0001 => "attempt to read a write-only object",
        0x0602_0000 => "object does not exist in the object dictionary",
        0x0604_0047 => "general internal incompatibility in the device",
        0x0606_0000 => "access failed due to a hardware error",
        0x0609_0011 => "sub-index does not exist",
        0x0800_0000 => "general error",
        0x0800_0020 => "data cannot be transferred or stored to the application",
        0x0800_0021 => "data cannot be transferred because of local control",
        0x0800_0022 => "data cannot be transferred because of the present device state",
        _ => "unknown abort code",
    }
}

/// Whether `frame` is the SDO answer of `node` for `index:subindex`; then its value.
/// Other frames (other nodes, TPDOs, heartbeats) give `Ok(None)`.
pub fn sdo_upload_value(
    frame: &CanFrame,
    node: u8,
    index: u16,
    subindex: u8,
) -> Result<Option<i32>, DriverError> {
    if frame.id != 0x580 + u16::from(node) || frame.data.len() < 4 {
        return Ok(None);
    }
    let d = &frame.data;
    if u16::from_le_bytes([d[1], d[2]]) != index || d[3] != subindex {
        return Ok(None);
    }
    let word = |d: &[u8]| {
        let mut b = [0u8; 4];
        let n = d.len().min(4);
        b[..n].copy_from_slice(&d[..n]);
        b
    };
    match d[0] {
        0x80 => {
            let code = u32::from_le_bytes(word(&d[4..]));
            Err(DriverError::SdoAbort {
                node,
                index,
                subindex,
                code,
                meaning: abort_meaning(code).into(),
            })
        }
        // Expedited, size indicated: 0x43 four bytes, 0x47 three, 0x4B two, 0x4F one.
        cmd @ (0x43 | 0x47 | 0x4B | 0x4F) if d.len() == 8 => {
            let bytes = 4 - usize::from((cmd >> 2) & 0x3);
            let raw = word(&d[4..4 + bytes]);
            let value = match bytes {
                1 => i32::from(raw[0] as i8),
                2 => i32::from(i16::from_le_bytes([raw[0], raw[1]])),
                3 => i32::from_le_bytes(raw) << 8 >> 8,
                _ => i32::from_le_bytes(raw),
            };
            Ok(Some(value))
        }
        _ => Err(DriverError::protocol(format!(
            "node {node}: SDO reply {frame} is not an expedited upload of {index:#06x}:{subindex}"
        ))),
    }
}

/// TPDO1 of `node` carrying the position actual value in its first four bytes.
pub fn tpdo_position(node: u8, counts: i32) -> CanFrame {
    CanFrame {
        id: TPDO1_BASE + u16::from(node),
        data: counts.to_le_bytes().to_vec(),
    }
}

fn one() -> f64 {
    1.0
}

/// One CiA 402 drive and its scaling from counts to the joint angle:
/// `q = sign · counts / (counts_per_revolution · gear_ratio) · 360° + offset_deg`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// The drive's CANopen node id (1-127).
    pub node: u8,
    /// Encoder counts per motor revolution.
    pub counts_per_revolution: f64,
    /// Motor revolutions per joint revolution.
    pub gear_ratio: f64,
    /// +1 or -1: the drive's direction against the joint's.
    #[serde(default = "one")]
    pub sign: f64,
    /// The joint angle at zero counts, degrees.
    #[serde(default)]
    pub offset_deg: f64,
}

impl Drive {
    /// Checks the numbers; `joint` counts from 1.
    pub fn validate(&self, joint: usize) -> Result<(), DriverError> {
        let ok = (1..=127).contains(&self.node)
            && self.counts_per_revolution > 0.0
            && self.gear_ratio.is_finite()
            && self.gear_ratio != 0.0
            && (self.sign == 1.0 || self.sign == -1.0)
            && self.offset_deg.is_finite();
        if !ok {
            return Err(DriverError::config(format!(
                "drive of joint {joint}: node must be 1-127, counts_per_revolution > 0, \
                 gear_ratio finite and not 0, sign +1 or -1, offset_deg finite"
            )));
        }
        Ok(())
    }

    /// Radians per count at the joint.
    pub fn rad_per_count(&self) -> f64 {
        std::f64::consts::TAU / (self.counts_per_revolution * self.gear_ratio).abs()
    }

    /// The joint angle (rad) at `counts`.
    pub fn joint(&self, counts: i32) -> f64 {
        self.sign * f64::from(counts) * std::f64::consts::TAU
            / (self.counts_per_revolution * self.gear_ratio)
            + self.offset_deg.to_radians()
    }

    /// The counts at joint angle `q` (rad), rounded.
    pub fn counts(&self, q: f64) -> i32 {
        let c = (q - self.offset_deg.to_radians()) * self.counts_per_revolution * self.gear_ratio
            / std::f64::consts::TAU
            * self.sign;
        c.round().clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sdo_reply_and_abort() {
        let (i, s) = POSITION_ACTUAL_VALUE;
        let reply = sdo_upload_reply(3, i, s, -123_456);
        assert_eq!(sdo_upload_value(&reply, 3, i, s).unwrap(), Some(-123_456));
        assert_eq!(sdo_upload_value(&reply, 4, i, s).unwrap(), None);
        let err = sdo_upload_value(&sdo_abort(3, i, s, 0x0602_0000), 3, i, s).unwrap_err();
        assert!(err.to_string().contains("object does not exist"), "{err}");
        let two = CanFrame {
            id: 0x583,
            data: vec![0x4B, 0x64, 0x60, 0, 0xFE, 0xFF, 0, 0],
        };
        assert_eq!(sdo_upload_value(&two, 3, i, s).unwrap(), Some(-2));
    }

    #[test]
    fn scale_round_trips() {
        let scale = Drive {
            node: 1,
            counts_per_revolution: 131_072.0,
            gear_ratio: 100.0,
            sign: -1.0,
            offset_deg: 10.0,
        };
        for q in [-3.0, -0.1, 0.0, 0.7, 3.1] {
            assert!(
                (scale.joint(scale.counts(q)) - q).abs() <= scale.rad_per_count() / 2.0 + 1e-15
            );
        }
        assert_eq!(scale.counts(10f64.to_radians()), 0);
    }
}
