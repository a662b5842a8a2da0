//! A classic CAN data frame with an 11-bit identifier, as both transports carry it.

use crate::drivers::DriverError;

/// A CAN 2.0A data frame: 11-bit identifier, up to 8 data bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CanFrame {
    /// The 11-bit identifier (COB-ID).
    pub id: u16,
    /// The data bytes (0 to 8).
    pub data: Vec<u8>,
}

impl CanFrame {
    /// A frame, checking the identifier and length.
    pub fn new(id: u16, data: &[u8]) -> Result<Self, DriverError> {
        if id > 0x7FF || data.len() > 8 {
            return Err(DriverError::protocol(format!(
                "a CAN frame has an 11-bit id and at most 8 bytes (id {id:#x}, {} bytes)",
                data.len()
            )));
        }
        Ok(Self {
            id,
            data: data.to_vec(),
        })
    }
}

impl std::fmt::Display for CanFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:03X}#", self.id)?;
        for b in &self.data {
            write!(f, "{b:02X}")?;
        }
        Ok(())
    }
}
