//! BYOC: facial animation for characters people bring themselves.
//!
//! The core knows nothing of C; `ffi` is a thin layer over it.
//! Pipeline: [`frame`] -> [`tracker`] ([`detector`], [`roi`], [`landmarker`], [`pose`])
//! ([`blendshapes`]) -> [`features`] -> [`adapter`] (per character) -> [`live`] driving, or a [`recording`] of
//! frames made into a [`clip`]
//! (keyframes, [`smoothing`], adjustments, [`feedback`]) -> [`binding`] to a mesh, [`export`].

/// cbindgen:ignore
pub mod adapter;
/// cbindgen:ignore
pub mod anchors;
/// cbindgen:ignore
pub mod binding;
/// cbindgen:ignore
pub mod blendshapes;
/// cbindgen:ignore
pub mod character;
/// cbindgen:ignore
pub mod clip;
/// cbindgen:ignore
pub mod dataset;
/// cbindgen:ignore
pub mod detector;
/// cbindgen:ignore
pub mod error;
/// cbindgen:ignore
pub mod export;
/// cbindgen:ignore
pub mod expressions;
/// cbindgen:ignore
pub mod features;
/// cbindgen:ignore
pub mod feedback;
/// cbindgen:ignore
pub mod frame;
pub mod ffi;
/// cbindgen:ignore
pub mod fsutil;
/// cbindgen:ignore
pub mod identity;
/// cbindgen:ignore
pub mod indices;
/// cbindgen:ignore
pub mod input;
/// cbindgen:ignore
pub mod landmarker;
/// cbindgen:ignore
pub mod linalg;
/// cbindgen:ignore
pub mod live;
/// cbindgen:ignore
pub mod recording;
/// cbindgen:ignore
pub mod model;
/// cbindgen:ignore
pub mod overlay;
/// cbindgen:ignore
pub mod pose;
/// cbindgen:ignore
pub mod reference;
/// cbindgen:ignore
pub mod render;
/// cbindgen:ignore
pub mod rng;
/// cbindgen:ignore
pub mod roi;
/// cbindgen:ignore
pub mod runtime;
/// cbindgen:ignore
pub mod sampling;
/// cbindgen:ignore
pub mod smoothing;
/// cbindgen:ignore
pub mod stats;
/// cbindgen:ignore
pub mod performance;
pub mod tracker;

pub use error::{Error, Result};
