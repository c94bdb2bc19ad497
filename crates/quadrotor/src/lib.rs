//! The quadrotor domain of quadrotor-fmu, in plain safe Rust that knows nothing of FMI.
//!
//! - [`dynamics`]: the plant's equations of motion and RK4 (docs/equations.md §1);
//! - [`trajectory`]: the waypoint segments (§2);
//! - [`control`]: desired roll and pitch, the sliding-mode law and the BP tuners (§3–§5);
//! - [`sim`]: the closed loop without any FMI layer, in the sampling order of §6;
//! - [`flight`]: the same loop on the composed plant (rotors, drag, wind, sensors) with its own
//!   controller sample period (docs/plant-options.md);
//! - [`metrics`]: tracking and chattering figures of a recorded run (docs/metrics.md).
//! - [`fmath`]: sin, cos, tanh, atan, exp… from the pure-Rust `libm` crate, so that every platform
//!   computes the same bits.
#![forbid(unsafe_code)]

pub mod control;
pub mod dynamics;
pub mod flight;
pub mod fmath;
pub mod metrics;
pub mod realistic;
pub mod sim;
pub mod trajectory;

/// True when every value is finite.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}
