//! (work in progress: module float)
