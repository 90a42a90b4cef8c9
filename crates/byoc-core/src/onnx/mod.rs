//! ONNX Runtime: finding and loading the library ([`runtime`]) and opening a model as a
//! checked session ([`model`]).

pub mod model;
pub mod runtime;
