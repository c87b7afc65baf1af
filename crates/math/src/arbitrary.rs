//! (work in progress) proptest strategies.
