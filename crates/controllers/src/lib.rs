//! idlearn controllers crate.
