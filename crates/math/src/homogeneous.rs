//! (work in progress: module homogeneous)
