//! (work in progress) xtask.
fn main() {}
