//! A small FMI 2.0 co-simulation master: loads an FMU and drives it through its C ABI.
