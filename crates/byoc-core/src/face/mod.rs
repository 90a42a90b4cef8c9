//! A frame to a tracked face: [`frame`] -> [`tracker`] ([`detector`], [`roi`],
//! [`landmarker`], [`pose`] against the [`reference`] face) -> [`blendshapes`] scores ->
//! the expression [`features`] an adapter reads, less what a turn alone shows of the face
//! ([`pose_calibration`]). [`overlay`] draws the result.

pub mod blendshapes;
pub mod detector;
pub mod features;
pub mod frame;
pub mod indices;
pub mod landmarker;
pub mod overlay;
pub mod pose;
pub mod pose_calibration;
pub mod reference;
pub mod roi;
pub mod tracker;
