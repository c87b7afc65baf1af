//! (work in progress: module stack)
