//! Per-vertex data carried alongside a mesh through I/O: normals, colours and named scalars.

use crate::error::{Error, Result};
use crate::trimesh::Vec3;

/// A named per-vertex scalar field (a mode, a signature, a distance).
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarField {
    /// Name as stored in the file (PLY property name, glTF attribute `_NAME`).
    pub name: String,
    /// One value per vertex.
    pub values: Vec<f64>,
}

/// Optional per-vertex attributes. Every present array has one entry per vertex.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VertexAttributes {
    /// Vertex normals (for example exact normals from a generator, or a PLY `nx ny nz`).
    pub normals: Option<Vec<Vec3>>,
    /// RGBA colours, 8 bits per channel.
    pub colors: Option<Vec<[u8; 4]>>,
    /// Named scalar fields.
    pub scalars: Vec<ScalarField>,
}

impl VertexAttributes {
    /// True when no attribute is present.
    pub fn is_empty(&self) -> bool {
        self.normals.is_none() && self.colors.is_none() && self.scalars.is_empty()
    }

    /// Check that every present array has `n` entries.
    pub fn check_len(&self, n: usize) -> Result<()> {
        let check = |what: &'static str, got: usize| {
            if got == n { Ok(()) } else { Err(Error::LengthMismatch { what, expected: n, got }) }
        };
        if let Some(v) = &self.normals {
            check("vertex normals", v.len())?;
        }
        if let Some(v) = &self.colors {
            check("vertex colours", v.len())?;
        }
        for s in &self.scalars {
            check("scalar field", s.values.len())?;
        }
        Ok(())
    }

    /// The scalar field called `name`, if present.
    pub fn scalar(&self, name: &str) -> Option<&ScalarField> {
        self.scalars.iter().find(|s| s.name == name)
    }
}
