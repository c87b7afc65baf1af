//! (work in progress) The course's identities.
