//! Linux SocketCAN (`socketcan` 4): a raw CAN socket on an interface such as `can0`.
//!
//! Machines without CAN support (no `can` module, no interface) fail to open the socket with
//! ENODEV or EAFNOSUPPORT; [`no_can_in_kernel`] tells that case apart, so that tests can skip.

use std::time::Duration;

use socketcan::{CanSocket, EmbeddedFrame, Socket, StandardId};

use super::{CanFrame, CanTransport};
use crate::drivers::DriverError;

/// A CAN channel on a SocketCAN interface.
pub struct SocketCanTransport {
    socket: CanSocket,
    interface: String,
}

/// Whether an error from opening a CAN socket means the kernel or machine has no CAN.
pub fn no_can_in_kernel(error: &std::io::Error) -> bool {
    // ENODEV (19): no such interface; EAFNOSUPPORT (97): no CAN protocol family.
    matches!(error.raw_os_error(), Some(19 | 97))
}

impl SocketCanTransport {
    /// Opens interface `interface`.
    pub fn open(interface: &str) -> Result<Self, DriverError> {
        let socket = CanSocket::open(interface).map_err(|e| {
            let hint = if no_can_in_kernel(&e) {
                " (this machine has no such CAN interface or no CAN support in the kernel; \
                 for a USB adapter use the slcan transport)"
            } else {
                ""
            };
            DriverError::disconnected(format!("SocketCAN {interface}"), format!("{e}{hint}"))
        })?;
        Ok(Self {
            socket,
            interface: interface.to_string(),
        })
    }

    fn link(&self) -> String {
        format!("SocketCAN {}", self.interface)
    }
}

impl CanTransport for SocketCanTransport {
    fn send(&mut self, frame: &CanFrame) -> Result<(), DriverError> {
        let id = StandardId::new(frame.id).ok_or_else(|| {
            DriverError::protocol(format!("CAN id {:#x} is not 11-bit", frame.id))
        })?;
        let out = socketcan::CanFrame::new(id, &frame.data)
            .ok_or_else(|| DriverError::protocol(format!("cannot build CAN frame {frame}")))?;
        self.socket
            .write_frame(&out)
            .map_err(|e| DriverError::disconnected(self.link(), e))
    }

    fn recv(&mut self, timeout: Duration) -> Result<CanFrame, DriverError> {
        let deadline = std::time::Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            let frame = self.socket.read_frame_timeout(left).map_err(|e| {
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock
                ) {
                    DriverError::timeout(format!("a CAN frame on {}", self.interface), timeout)
                } else {
                    DriverError::disconnected(self.link(), e)
                }
            })?;
            // Error and remote frames and extended identifiers are not CANopen replies.
            if let socketcan::CanFrame::Data(data) = frame
                && let socketcan::Id::Standard(id) = data.id()
            {
                return CanFrame::new(id.as_raw(), data.data());
            }
        }
    }

    fn describe(&self) -> String {
        self.link()
    }
}
