//! (work in progress: module geometry)
