//! Synthetic training data: a [`character`] is [`render`]ed with random coefficients
//! ([`sampling`], [`expressions`], recorded [`performance`]s), optionally through an
//! [`identity`] warp, and read by the base model at its [`anchors`] into a [`dataset`].
//! Other faces' datasets make the [`library`] an adapter also trains on.

pub mod anchors;
pub mod character;
pub mod dataset;
pub mod expressions;
pub mod identity;
pub mod library;
pub mod motions;
pub mod performance;
pub mod render;
pub mod retarget;
pub mod sampling;
pub mod sides;
