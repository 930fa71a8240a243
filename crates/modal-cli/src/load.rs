//! Reading a mesh file for a command, optionally through the explicit repair step
//! (`--repair`: `mesh_core::io::read_raw` then `RawMeshFile::repair` with the default options:
//! drop invalid, collapsed, degenerate and duplicate elements, merge exactly coincident
//! vertices, remove unreferenced vertices).

use crate::error::Result;
use crate::output::RepairSummary;
use mesh_core::io::{self, MeshFile};
use mesh_core::repair::RepairOptions;
use std::path::Path;

/// Read `path`; with `repair`, repair it and summarise what changed. Tetrahedra the reader
/// reoriented (`MeshFile::reoriented_tets`) are said in a note on stderr.
pub fn read(path: &Path, repair: bool) -> Result<(MeshFile, Option<RepairSummary>)> {
    let (file, summary) = read_quiet(path, repair)?;
    if let Some(line) = reoriented_note(path, &file) {
        eprintln!("{line}");
    }
    Ok((file, summary))
}

/// The note for tetrahedra reoriented on read, if any.
pub fn reoriented_note(path: &Path, file: &MeshFile) -> Option<String> {
    (file.reoriented_tets > 0).then(|| {
        format!(
            "note: {}: {} of {} tetrahedra reoriented (vertex order reversed so every rest volume is positive)",
            path.display(),
            file.reoriented_tets,
            file.mesh.n_elements()
        )
    })
}

fn read_quiet(path: &Path, repair: bool) -> Result<(MeshFile, Option<RepairSummary>)> {
    if !repair {
        return Ok((io::read(path)?, None));
    }
    let (file, report) = io::read_raw(path)?.repair(&RepairOptions::default())?;
    let summary = RepairSummary {
        invalid_elements: report.invalid_elements.len(),
        merged_vertices: report.merged_vertices,
        collapsed_elements: report.collapsed_elements.len(),
        degenerate_elements: report.degenerate_elements.len(),
        duplicate_elements: report.duplicate_elements.len(),
        removed_vertices: report.removed_vertices,
        reoriented_elements: report.reoriented_elements,
    };
    Ok((file, Some(summary)))
}

impl RepairSummary {
    /// One line for stderr, e.g. `repaired m.obj: 2 degenerate, 1 duplicate element(s) dropped; …`.
    pub fn line(&self, path: &Path) -> String {
        format!(
            "repaired {}: dropped {} invalid, {} collapsed, {} degenerate, {} duplicate element(s); merged {} and removed {} vertex(es); reoriented {} triangle(s)",
            path.display(),
            self.invalid_elements,
            self.collapsed_elements,
            self.degenerate_elements,
            self.duplicate_elements,
            self.merged_vertices,
            self.removed_vertices,
            self.reoriented_elements
        )
    }
}
