//! Serial line settings as cell files write them: baud rate and framing such as `8N1` or `8E1`.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serialport::{DataBits, Parity, StopBits};

use super::DriverError;

/// Data bits, parity and stop bits, written `8N1`, `8E1`, `7O2`, ...
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Framing {
    /// Data bits per character.
    pub data_bits: DataBits,
    /// Parity bit.
    pub parity: Parity,
    /// Stop bits.
    pub stop_bits: StopBits,
}

impl Framing {
    /// Eight data bits, no parity, one stop bit.
    pub const EIGHT_N_ONE: Self = Self {
        data_bits: DataBits::Eight,
        parity: Parity::None,
        stop_bits: StopBits::One,
    };

    /// Reads `8N1`-style text.
    pub fn parse(text: &str) -> Result<Self, DriverError> {
        let bad = || {
            DriverError::config(format!(
                "framing {text:?}: expected data bits (5-8), parity (N, E or O) and stop bits \
                 (1 or 2), such as \"8N1\" or \"8E1\""
            ))
        };
        let chars: Vec<char> = text.trim().chars().collect();
        let [d, p, s] = chars[..] else {
            return Err(bad());
        };
        let data_bits = match d {
            '5' => DataBits::Five,
            '6' => DataBits::Six,
            '7' => DataBits::Seven,
            '8' => DataBits::Eight,
            _ => return Err(bad()),
        };
        let parity = match p.to_ascii_uppercase() {
            'N' => Parity::None,
            'E' => Parity::Even,
            'O' => Parity::Odd,
            _ => return Err(bad()),
        };
        let stop_bits = match s {
            '1' => StopBits::One,
            '2' => StopBits::Two,
            _ => return Err(bad()),
        };
        Ok(Self {
            data_bits,
            parity,
            stop_bits,
        })
    }

    /// Data bits per character, as a number.
    pub fn data_count(&self) -> u32 {
        match self.data_bits {
            DataBits::Five => 5,
            DataBits::Six => 6,
            DataBits::Seven => 7,
            DataBits::Eight => 8,
        }
    }

    /// Bits on the line per character (start bit, data, parity, stop).
    pub fn bits_per_char(&self) -> u32 {
        let data = self.data_count();
        let parity = u32::from(self.parity != Parity::None);
        let stop = if self.stop_bits == StopBits::Two {
            2
        } else {
            1
        };
        1 + data + parity + stop
    }

    /// The builder for `path` at `baud` with this framing.
    pub fn builder(&self, path: &str, baud: u32) -> serialport::SerialPortBuilder {
        serialport::new(path, baud)
            .data_bits(self.data_bits)
            .parity(self.parity)
            .stop_bits(self.stop_bits)
    }
}

impl std::fmt::Display for Framing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = match self.parity {
            Parity::None => 'N',
            Parity::Even => 'E',
            Parity::Odd => 'O',
        };
        let s = if self.stop_bits == StopBits::Two {
            2
        } else {
            1
        };
        write!(f, "{}{p}{s}", self.data_count())
    }
}

impl Serialize for Framing {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for Framing {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        Self::parse(&text).map_err(serde::de::Error::custom)
    }
}

impl Default for Framing {
    fn default() -> Self {
        Self::EIGHT_N_ONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints() {
        for text in ["8N1", "8E1", "7O2", "5N1"] {
            assert_eq!(Framing::parse(text).unwrap().to_string(), text);
        }
        assert_eq!(Framing::parse("8E1").unwrap().bits_per_char(), 11);
        assert_eq!(Framing::EIGHT_N_ONE.bits_per_char(), 10);
        assert!(Framing::parse("9N1").is_err());
        assert!(Framing::parse("8X1").is_err());
    }
}
