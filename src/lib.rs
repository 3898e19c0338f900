//! lambda-arm: a planar two-joint, six-muscle arm driven by the λ model of the
//! equilibrium-point hypothesis (Gribble & Ostry 1996), exported as an FMI 2.0
//! Co-Simulation FMU.
//!
//! - [`model`]: the physics, plain Rust.
//! - [`variables`]: the one table of FMI variables (names, value references,
//!   units, ranges, start values) from which the XML and docs are generated.

pub mod fmi;
pub mod model;
pub mod variables;
