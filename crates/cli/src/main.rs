//! idlearn command-line interface.
fn main() {}
