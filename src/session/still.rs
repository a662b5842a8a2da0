//! Whether the arm stands still: a touch is taken only then.
//!
//! The rule: the arm is still when no joint has moved further than the tolerance from where it
//! stood when the wait began, for at least the hold time. Any larger move starts the wait again
//! from there. Time is the snapshots' own (the detector has no clock), so the same snapshots
//! always give the same answer.

use super::event::Stillness;

/// Follows the joint snapshots and tells whether the arm stands still.
#[derive(Debug, Clone)]
pub struct StillDetector {
    rule: Stillness,
    anchor: Option<(f64, Vec<f64>)>,
    last_at: Option<f64>,
}

impl StillDetector {
    /// A detector with this rule.
    pub fn new(rule: Stillness) -> Self {
        Self {
            rule,
            anchor: None,
            last_at: None,
        }
    }

    /// Takes the next snapshot (time in s, joints in deg).
    pub fn observe(&mut self, at: f64, joints: &[f64]) {
        let went_back = self.last_at.is_some_and(|last| at < last || at.is_nan());
        let moved = went_back
            || match &self.anchor {
                Some((_, anchor)) => {
                    anchor.len() != joints.len()
                        || !anchor
                            .iter()
                            .zip(joints)
                            .all(|(a, q)| (q - a).abs() <= self.rule.tolerance_deg)
                }
                None => true,
            };
        if moved {
            self.anchor = Some((at, joints.to_vec()));
        }
        self.last_at = Some(at);
    }

    /// Forgets everything: after a link fault the next snapshots start the wait again.
    pub fn reset(&mut self) {
        self.anchor = None;
        self.last_at = None;
    }

    /// How long the arm has stood still so far (s); 0 before any snapshot.
    pub fn still_for(&self) -> f64 {
        match (&self.anchor, self.last_at) {
            (Some((since, _)), Some(at)) => at - since,
            _ => 0.0,
        }
    }

    /// When the current still period began (the snapshot time), if there is one.
    pub fn since(&self) -> Option<f64> {
        self.anchor.as_ref().map(|(since, _)| *since)
    }

    /// Whether the arm has stood still for the hold time.
    pub fn is_still(&self) -> bool {
        self.anchor.is_some() && self.still_for() >= self.rule.hold_s
    }

    /// The rule.
    pub fn rule(&self) -> Stillness {
        self.rule
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULE: Stillness = Stillness {
        tolerance_deg: 0.01,
        hold_s: 0.5,
    };

    #[test]
    fn still_after_hold_time() {
        let mut d = StillDetector::new(RULE);
        assert!(!d.is_still());
        for i in 0..=10 {
            let t = f64::from(i) * 0.05;
            d.observe(t, &[10.0, 20.0 + 0.004 * f64::from(i % 2)]);
            assert_eq!(d.is_still(), t >= 0.5 - 1e-12, "t={t}");
        }
    }

    #[test]
    fn a_move_restarts_the_wait() {
        let mut d = StillDetector::new(RULE);
        d.observe(0.0, &[0.0, 0.0]);
        d.observe(0.6, &[0.0, 0.0]);
        assert!(d.is_still());
        d.observe(0.7, &[0.0, 0.02]);
        assert!(!d.is_still());
        d.observe(1.1, &[0.0, 0.025]);
        assert!(!d.is_still());
        d.observe(1.2, &[0.0, 0.028]);
        assert!(d.is_still());
    }

    #[test]
    fn slow_creep_is_not_still() {
        let mut d = StillDetector::new(RULE);
        for i in 0..100 {
            let t = f64::from(i) * 0.05;
            d.observe(t, &[0.003 * f64::from(i)]);
            assert!(d.still_for() < 0.5, "creep taken as still at t={t}");
        }
    }

    #[test]
    fn nan_and_time_going_back_are_moves() {
        let mut d = StillDetector::new(RULE);
        d.observe(0.0, &[0.0]);
        d.observe(1.0, &[f64::NAN]);
        assert!(!d.is_still());
        d.observe(0.0, &[0.0]);
        d.observe(2.0, &[0.0]);
        assert!(d.is_still());
        d.observe(1.5, &[0.0]);
        assert!(!d.is_still());
        d.reset();
        assert_eq!(d.still_for(), 0.0);
    }
}
