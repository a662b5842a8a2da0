//! The typed faults of every controller link, so that the session can show and recover from them.

use std::time::Duration;

/// What went wrong on a controller link. Every variant says which request, joint or register.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriverError {
    /// No (complete) reply within the link's timeout.
    #[error("timeout: no reply to {what} within {} ms", after.as_millis())]
    Timeout {
        /// The request that went unanswered.
        what: String,
        /// How long the link waited.
        after: Duration,
    },
    /// The link is down (closed port, refused or dropped connection); it reconnects with backoff.
    #[error("disconnected from {link}: {detail}")]
    Disconnected {
        /// The link (address or device).
        link: String,
        /// What the operating system or the peer said.
        detail: String,
    },
    /// A reply that does not follow the protocol (garbled line, wrong length, wrong prefix).
    #[error("protocol error: {detail}")]
    Protocol {
        /// What was wrong, with the offending text or bytes.
        detail: String,
    },
    /// A Modbus RTU reply whose CRC does not match its bytes.
    #[error("CRC error: {detail}")]
    Crc {
        /// The frame and the CRC found and expected.
        detail: String,
    },
    /// The controller answered a Modbus request with an exception.
    #[error("Modbus exception {code:#04x} ({name}) for register {register}")]
    Exception {
        /// The exception code (1 illegal function, 2 illegal data address, ...).
        code: u8,
        /// The exception's name.
        name: String,
        /// The first register of the request.
        register: u16,
    },
    /// A CANopen drive aborted an SDO transfer.
    #[error("SDO abort from node {node} for {index:#06x}:{subindex}: {code:#010x} ({meaning})")]
    SdoAbort {
        /// The node that aborted.
        node: u8,
        /// The object index asked for.
        index: u16,
        /// The object sub-index.
        subindex: u8,
        /// The CiA 301 abort code.
        code: u32,
        /// What the abort code means.
        meaning: String,
    },
    /// A joint value outside the robot's limits.
    #[error("joint {joint} = {value} is outside its limits [{}, {}] (internal units: rad or mm)", limits.0, limits.1)]
    OutOfRange {
        /// The joint's name.
        joint: String,
        /// The value read (rad or mm).
        value: f64,
        /// The joint's lower and upper limit (rad or mm).
        limits: (f64, f64),
    },
    /// The data is older than the link accepts (a drive stopped sending, a counter stopped).
    #[error("stale data: {detail}")]
    Stale {
        /// Which source and how old.
        detail: String,
    },
    /// A value that is NaN or infinite.
    #[error("{what} is not a finite number ({value})")]
    NotFinite {
        /// Which joint, register or field.
        what: String,
        /// The value read.
        value: f64,
    },
    /// The link cannot do this at all.
    #[error("not supported: {detail}")]
    Unsupported {
        /// What is not supported, and what to do instead.
        detail: String,
    },
    /// The wiring of the link is inconsistent (found when the link is built).
    #[error("wiring: {detail}")]
    Config {
        /// What is wrong in the wiring.
        detail: String,
    },
    /// A replayed recording has no more snapshots.
    #[error("the recording {path} has no more snapshots (played {played})")]
    EndOfRecording {
        /// The recording.
        path: String,
        /// How many snapshots were played.
        played: u64,
    },
    /// The user frame read back differs from the one written.
    #[error("read-back mismatch for user frame {number}: {detail}")]
    ReadBackMismatch {
        /// The user frame number.
        number: u32,
        /// Which component differs, by how much, against the tolerance.
        detail: String,
    },
}

impl DriverError {
    /// A timeout on `what` after `after`.
    pub fn timeout(what: impl Into<String>, after: Duration) -> Self {
        Self::Timeout {
            what: what.into(),
            after,
        }
    }

    /// A protocol error with `detail`.
    pub fn protocol(detail: impl Into<String>) -> Self {
        Self::Protocol {
            detail: detail.into(),
        }
    }

    /// A broken link to `link`, with the cause.
    pub fn disconnected(link: impl Into<String>, detail: impl std::fmt::Display) -> Self {
        Self::Disconnected {
            link: link.into(),
            detail: detail.to_string(),
        }
    }

    /// A wiring error with `detail`.
    pub fn config(detail: impl Into<String>) -> Self {
        Self::Config {
            detail: detail.into(),
        }
    }

    /// Whether the link must be reopened before the next request (the connection is gone or
    /// its byte stream can no longer be trusted).
    pub fn needs_reconnect(&self) -> bool {
        matches!(
            self,
            Self::Disconnected { .. }
                | Self::Timeout { .. }
                | Self::Protocol { .. }
                | Self::Crc { .. }
        )
    }
}
