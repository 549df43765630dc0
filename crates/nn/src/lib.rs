//! idlearn nn crate.
