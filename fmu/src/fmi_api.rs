//! What the packager takes from the FMI layer: the GUID, the log categories,
//! the model identifier and the capability flags. The XML states exactly what
//! the binary declares about itself.

pub use lambda_arm::fmi::{guid, Capabilities, CAPABILITIES, LOG_CATEGORIES, MODEL_IDENTIFIER};
