//! (work in progress: module camera)
