//! (work in progress: module frame)
