//! The arm and muscle plant as plain Rust: no FFI here.

pub mod arm;
pub mod flash;
mod jump;
pub mod kernels;
pub mod muscle;
pub mod params;
pub mod sim;
pub mod statics;
pub mod stepping;

pub use params::{Parameters, MUSCLE_COUNT, MUSCLE_NAMES};
pub use sim::{InputRates, Inputs, Outputs, SimError, Simulator, State, StateView};
pub use stepping::Undo;
