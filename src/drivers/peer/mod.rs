//! Protocol peers: the controller side of the serial and slcan links on pseudo-terminals, with
//! faults that can be injected. Tests, benchmarks and the simulated controller run them beside
//! the real link (the Modbus peers are in [`crate::drivers::modbus::serve`]).

pub mod serial_ascii;
pub mod slcan_drives;

use std::sync::{
    Arc,
    atomic::{AtomicBool, Ordering},
};
use std::thread::JoinHandle;

use serialport::{SerialPort, TTYPort};

/// A peer thread on the master side of a pseudo-terminal; dropping it stops the thread.
#[derive(Debug)]
pub struct PtyPeer {
    /// The device a link opens (the pseudo-terminal's slave side).
    pub port: String,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    _slave: TTYPort,
}

impl PtyPeer {
    /// Starts `serve` on a new pseudo-terminal's master; it runs until `stop` is set.
    pub fn start(
        name: &str,
        serve: impl FnOnce(TTYPort, Arc<AtomicBool>) + Send + 'static,
    ) -> std::io::Result<Self> {
        let (master, slave) = TTYPort::pair().map_err(std::io::Error::other)?;
        let port = slave
            .name()
            .ok_or_else(|| std::io::Error::other("the pseudo-terminal has no name"))?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name(format!("{name} {port}"))
            .spawn(move || serve(master, flag))?;
        Ok(Self {
            port,
            stop,
            thread: Some(thread),
            _slave: slave,
        })
    }
}

impl Drop for PtyPeer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Whether a peer loop should stop.
fn stopped(flag: &AtomicBool) -> bool {
    flag.load(Ordering::Relaxed)
}
