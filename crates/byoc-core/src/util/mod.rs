//! Small shared pieces: atomic file writes ([`fsutil`]), dense [`linalg`], the seeded
//! [`rng`], summary [`stats`].

pub mod fsutil;
pub mod linalg;
pub mod rng;
pub mod stats;
