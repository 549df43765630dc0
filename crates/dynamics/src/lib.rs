//! idlearn dynamics crate.
