//! Landmark index sets (lips, eyes, brows, irises, oval, nose, tessellation) extracted
//! from MediaPipe's `face_mesh_connections.py` at provisioning time.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};

#[derive(Clone, Debug, Deserialize)]
pub struct IndexSet {
    pub points: Vec<usize>,
    pub edges: Vec<[usize; 2]>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct FaceIndices {
    pub format_version: u32,
    pub landmarks: usize,
    pub sets: BTreeMap<String, IndexSet>,
}

impl FaceIndices {
    pub const FILE: &'static str = "face_indices.json";

    pub fn load(home: &Path) -> Result<FaceIndices> {
        let path = home.join(Self::FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let f: FaceIndices = serde_json::from_str(&text).map_err(|e| Error::format(path.display().to_string(), e.to_string()))?;
        if f.format_version != 1 || f.landmarks != crate::face::landmarker::NUM_LANDMARKS {
            return Err(Error::format(path.display().to_string(), "unsupported format_version or landmark count"));
        }
        Ok(f)
    }

    pub fn set(&self, name: &str) -> Result<&IndexSet> {
        self.sets.get(name).ok_or_else(|| Error::format(Self::FILE, format!("no index set `{name}`")))
    }

    /// Edges of the expression-relevant contours (lips, eyes, brows, oval).
    pub fn contour_edges(&self) -> Vec<[usize; 2]> {
        ["lips", "left_eye", "right_eye", "left_eyebrow", "right_eyebrow", "face_oval"]
            .iter()
            .filter_map(|n| self.sets.get(*n))
            .flat_map(|s| s.edges.iter().copied())
            .filter(|e| e[0] < self.landmarks && e[1] < self.landmarks)
            .collect()
    }
}
