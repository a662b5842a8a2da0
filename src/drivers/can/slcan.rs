//! slcan, the ASCII serial-line protocol of USB-CAN adapters (Lawicel): `S6\r` sets
//! 500 kbit/s, `O\r` opens the channel, `tIIILDD..\r` carries a standard frame. The adapter
//! acknowledges commands with `\r` (or `z\r` for a sent frame) and refuses with BEL (`\x07`).

use std::time::{Duration, Instant};

use serialport::TTYPort;

use super::{CanFrame, CanTransport};
use crate::drivers::DriverError;
use crate::drivers::line::{LineIo, open, printable};
use crate::drivers::line_settings::Framing;

/// The BEL byte an adapter answers an error with.
pub const BEL: u8 = 0x07;

/// The slcan `S` code of a bit rate in bit/s.
pub fn bitrate_code(bitrate: u32) -> Result<u8, DriverError> {
    let codes = [
        10_000, 20_000, 50_000, 100_000, 125_000, 250_000, 500_000, 800_000, 1_000_000,
    ];
    codes
        .iter()
        .position(|b| *b == bitrate)
        .map(|i| i as u8)
        .ok_or_else(|| {
            DriverError::config(format!(
                "slcan bit rate {bitrate}: must be one of {codes:?} bit/s"
            ))
        })
}

/// `frame` as an slcan line, `\r` included.
pub fn encode(frame: &CanFrame) -> String {
    let mut line = format!("t{:03X}{:X}", frame.id, frame.data.len());
    for b in &frame.data {
        line.push_str(&format!("{b:02X}"));
    }
    line.push('\r');
    line
}

/// The frame in an slcan `t` line (without its `\r`).
pub fn decode(line: &[u8]) -> Result<CanFrame, DriverError> {
    let bad = |why: &str| DriverError::protocol(format!("slcan line {:?}: {why}", printable(line)));
    let text = std::str::from_utf8(line).map_err(|_| bad("not ASCII"))?;
    let body = text
        .strip_prefix('t')
        .ok_or_else(|| bad("not a standard frame"))?;
    if body.len() < 4 || !body.is_ascii() {
        return Err(bad("too short"));
    }
    let id = u16::from_str_radix(&body[..3], 16).map_err(|_| bad("bad identifier"))?;
    let len = usize::from_str_radix(&body[3..4], 16).map_err(|_| bad("bad length"))?;
    let hex = &body[4..];
    if len > 8 || hex.len() != 2 * len {
        return Err(bad("length does not match the data"));
    }
    let data = (0..len)
        .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).map_err(|_| bad("bad data")))
        .collect::<Result<Vec<u8>, _>>()?;
    CanFrame::new(id, &data)
}

/// A CAN channel through an slcan adapter on a serial device.
pub struct SlcanTransport {
    io: LineIo<TTYPort>,
}

impl SlcanTransport {
    /// Opens the adapter at `port` (`baud` on the serial side), sets `bitrate` and opens the
    /// CAN channel, each command confirmed within `timeout`.
    pub fn open(
        port: &str,
        baud: u32,
        bitrate: u32,
        timeout: Duration,
    ) -> Result<Self, DriverError> {
        let code = bitrate_code(bitrate)?;
        let mut io = open(port, baud, Framing::EIGHT_N_ONE)?;
        // Close first: an adapter left open refuses `S`. Its answer does not matter.
        io.send(b"C\r")?;
        let _ = io.read_line(&[b'\r', BEL], timeout, "slcan C (close)");
        let mut transport = Self { io };
        transport.command(&format!("S{code}\r"), timeout)?;
        transport.command("O\r", timeout)?;
        Ok(transport)
    }

    fn command(&mut self, command: &str, timeout: Duration) -> Result<(), DriverError> {
        self.io.send(command.as_bytes())?;
        let what = format!("slcan {}", command.trim_end());
        let (_, end) = self.io.read_line(&[b'\r', BEL], timeout, &what)?;
        if end == BEL {
            return Err(DriverError::protocol(format!(
                "the slcan adapter refused {what} (is the channel already open, the bit rate \
                 supported?)"
            )));
        }
        Ok(())
    }
}

impl CanTransport for SlcanTransport {
    fn send(&mut self, frame: &CanFrame) -> Result<(), DriverError> {
        self.io.send(encode(frame).as_bytes())
    }

    fn recv(&mut self, timeout: Duration) -> Result<CanFrame, DriverError> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let (line, end) = self.io.read_line(&[b'\r', BEL], left, "a CAN frame")?;
            if end == BEL {
                return Err(DriverError::protocol(
                    "the slcan adapter reported an error (BEL): bus off or buffer overrun?",
                ));
            }
            // Acknowledgements of sent frames and commands.
            if line.is_empty() || line == b"z" || line == b"Z" {
                continue;
            }
            return decode(&line);
        }
    }

    fn describe(&self) -> String {
        format!("slcan {}", self.io.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_round_trip() {
        let frame = CanFrame::new(0x601, &[0x40, 0x64, 0x60, 0, 0, 0, 0, 0]).unwrap();
        let line = encode(&frame);
        assert_eq!(line, "t60184064600000000000\r");
        assert_eq!(decode(line.trim_end().as_bytes()).unwrap(), frame);
        assert_eq!(decode(b"t0800").unwrap(), CanFrame::new(0x80, &[]).unwrap());
    }

    #[test]
    fn bad_lines_are_protocol_errors() {
        for line in [&b"t60184064"[..], b"x123", b"t6G18", b"t", b"t1239"] {
            assert!(
                matches!(decode(line), Err(DriverError::Protocol { .. })),
                "{line:?}"
            );
        }
    }

    #[test]
    fn bitrates() {
        assert_eq!(bitrate_code(500_000).unwrap(), 6);
        assert!(bitrate_code(333_000).is_err());
    }
}
