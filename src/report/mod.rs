//! Reports of recorded runs: SVG figures.
#![forbid(unsafe_code)]

pub mod svg;
