//! BYOC: facial animation for characters people bring themselves.
//!
//! The core knows nothing of C; `ffi` (later) is a thin layer over it.
//! Pipeline: [`frame`] -> [`tracker`] ([`detector`], [`roi`], [`landmarker`], [`pose`])
//! -> [`features`] -> adapters (per character) -> clips and exports.

pub mod adapter;
pub mod character;
pub mod dataset;
pub mod detector;
pub mod error;
pub mod features;
pub mod frame;
pub mod fsutil;
pub mod indices;
pub mod input;
pub mod landmarker;
pub mod linalg;
pub mod model;
pub mod overlay;
pub mod pose;
pub mod reference;
pub mod render;
pub mod rng;
pub mod roi;
pub mod runtime;
pub mod sampling;
pub mod stats;
pub mod tracker;

pub use error::{Error, Result};
