//! (work in progress) Transform benches.
fn main() {}
