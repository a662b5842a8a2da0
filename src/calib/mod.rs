//! The calibration core: pure math that turns touched points into frames and corrections.
