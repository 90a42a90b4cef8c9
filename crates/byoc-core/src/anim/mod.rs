//! Animation: [`live`] driving one frame at a time, or a [`recording`] of frames made into
//! a [`clip`] (keyframes, [`smoothing`], adjustments logged for [`feedback`]); the
//! [`binding`] of an adapter's names to a mesh; a performer's [`range`]; [`export`]s for other tools.

pub mod binding;
pub mod clip;
pub mod export;
pub mod feedback;
pub mod live;
pub mod range;
pub mod recording;
pub mod smoothing;
