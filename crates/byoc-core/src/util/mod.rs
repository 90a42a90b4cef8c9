//! Small shared pieces: atomic file writes ([`fsutil`]), a stable [`hash`], dense
//! [`linalg`], the seeded [`rng`], summary [`stats`].

pub mod fsutil;
pub mod hash;
pub mod linalg;
pub mod rng;
pub mod stats;
