//! The quadrotor-fmu command's library: packaging the FMUs ([`package`]), the paper scenario
//! through the packaged FMUs ([`paper`]) and its report ([`report`]: CSV, metrics, SVG); a foreign
//! plant FMU flown through a map file ([`fly`], [`map`]) or written out as an SSP ([`ssp`]); the
//! flight-condition study ([`study`]).
#![forbid(unsafe_code)]

pub mod fly;
pub mod map;
pub mod package;
pub mod paper;
pub mod report;
pub mod ssp;
pub mod study;
