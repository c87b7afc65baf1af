//! (work in progress: module invariants)
