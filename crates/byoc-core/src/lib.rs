//! BYOC's core: facial animation for characters people bring themselves, with no C, no
//! command line, no terminal and no external tools (the C ABI is the `byoc` crate at the
//! top of the repository, the command line `crates/byoc-cli`).
//!
//! The folders follow the pipeline:
//! - [`face`]: a frame to a tracked face: detector, landmarks, head pose, MediaPipe's
//!   blendshape scores, and the expression features an adapter reads;
//! - [`synth`]: characters (glTF / VRM), rendering them, random rule-constrained
//!   coefficients and the training datasets made from them;
//! - [`adapter`]: the per-character MLP: training, metrics, its file;
//! - [`anim`]: driving a character live or recording frames into a clip (keyframes,
//!   smoothing, adjustments and their feedback log), binding to a mesh, exports;
//! - [`onnx`]: finding ONNX Runtime and opening the models;
//! - [`util`]: atomic files, linear algebra, the seeded RNG, summary statistics.

pub mod adapter;
pub mod anim;
pub mod error;
pub mod face;
pub mod onnx;
pub mod synth;
pub mod util;

pub use error::{Error, Result};
