//! (work in progress: module affine)
