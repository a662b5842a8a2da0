//! Reconnect with backoff: when a dropped link may be tried again.

use std::time::{Duration, Instant};

use super::DriverError;

/// Exponential backoff between reconnect attempts (doubling from `initial` up to `max`).
///
/// A link keeps one; a request on a dropped link tries to reconnect only once the wait has
/// passed, and otherwise fails at once, so that no call blocks longer than its timeout.
#[derive(Debug, Clone)]
pub struct Backoff {
    initial: Duration,
    max: Duration,
    wait: Duration,
    not_before: Option<Instant>,
}

impl Backoff {
    /// A backoff starting at `initial` and doubling up to `max`.
    pub fn new(initial: Duration, max: Duration) -> Self {
        Self {
            initial,
            max,
            wait: initial,
            not_before: None,
        }
    }

    /// Whether a reconnect may be tried now; if not, how long is left.
    pub fn ready(&self) -> Result<(), Duration> {
        match self.not_before {
            Some(at) => {
                let now = Instant::now();
                if now >= at { Ok(()) } else { Err(at - now) }
            }
            None => Ok(()),
        }
    }

    /// Records a failed attempt: the next one waits longer.
    ///
    /// While a wait is running this does nothing: the failure is then the refusal of
    /// [`Self::attempt`] itself (or the same drop reported twice), and counting it would push
    /// the reconnect further out on every call, so that a link polled faster than the longest
    /// wait never reconnected.
    pub fn failed(&mut self) {
        if self.ready().is_err() {
            return;
        }
        self.not_before = Some(Instant::now() + self.wait);
        self.wait = (self.wait * 2).min(self.max);
    }

    /// Records a success: the next failure starts from the initial wait again.
    pub fn succeeded(&mut self) {
        self.wait = self.initial;
        self.not_before = None;
    }
}

impl Backoff {
    /// Opens a link with `open` if the backoff allows it now; otherwise fails at once with
    /// [`DriverError::Disconnected`] saying when `link` is tried again. Records the outcome.
    pub fn attempt<T>(
        &mut self,
        link: &str,
        open: impl FnOnce() -> Result<T, DriverError>,
    ) -> Result<T, DriverError> {
        if let Err(left) = self.ready() {
            return Err(DriverError::disconnected(
                link,
                format!("reconnecting in {} ms", left.as_millis()),
            ));
        }
        let result = open();
        match &result {
            Ok(_) => self.succeeded(),
            Err(_) => self.failed(),
        }
        result
    }
}

impl Default for Backoff {
    fn default() -> Self {
        Self::new(Duration::from_millis(100), Duration::from_secs(5))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_up_to_max_and_resets() {
        let mut b = Backoff::new(Duration::from_millis(10), Duration::from_millis(35));
        assert!(b.ready().is_ok());
        b.failed();
        assert!(b.ready().is_err());
        assert_eq!(b.wait, Duration::from_millis(20));
        for _ in 0..2 {
            b.not_before = Some(Instant::now());
            b.failed();
        }
        assert_eq!(b.wait, Duration::from_millis(35));
        b.succeeded();
        assert!(b.ready().is_ok());
        assert_eq!(b.wait, Duration::from_millis(10));
    }

    /// Found by the fault soak: every refused call counted as a failure, so a link polled
    /// faster than the longest wait never reconnected.
    #[test]
    fn failures_during_the_wait_do_not_extend_it() {
        let mut b = Backoff::new(Duration::from_millis(30), Duration::from_secs(5));
        b.failed();
        let until = b.not_before;
        for _ in 0..100 {
            assert!(b.attempt("link", || Ok::<(), DriverError>(())).is_err());
            b.failed();
        }
        assert_eq!(b.not_before, until);
        std::thread::sleep(Duration::from_millis(35));
        assert!(b.attempt("link", || Ok::<(), DriverError>(())).is_ok());
    }
}
