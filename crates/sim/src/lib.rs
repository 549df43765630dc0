//! idlearn sim crate.
