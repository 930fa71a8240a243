//! The small files a scene names: poses (a mesh file, or `x y z` text lines) and numbers
//! (velocities of rods, generalised coordinates). Text files take `#` comments and blank lines;
//! errors name the file and the line.

use crate::error::{Error, Result};
use mesh_core::Vec3;
use std::path::Path;

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
}

fn line_error(path: &Path, line: usize, reason: impl Into<String>) -> Error {
    Error::Scene { file: path.to_path_buf(), field: format!("line {line}"), reason: reason.into() }
}

/// Whether `path` is a text file of numbers rather than a mesh (by extension: `.txt`, `.xyz`,
/// `.dat`, `.csv`, or none).
fn is_text(path: &Path) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        None => true,
        Some(e) => matches!(e.to_ascii_lowercase().as_str(), "txt" | "xyz" | "dat" | "csv"),
    }
}

/// Points of a pose or vector-field file: a mesh file (its vertices in file order; connectivity
/// is not read, so a deformed pose may flatten elements) or text with three numbers per line
/// (`,` also separates).
pub(crate) fn read_points(path: &Path) -> Result<Vec<Vec3>> {
    if !is_text(path) {
        return Ok(mesh_core::io::read_raw(path)?.positions);
    }
    let text = read_text(path)?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let nums = numbers(path, i + 1, body)?;
        if nums.len() != 3 {
            return Err(line_error(
                path,
                i + 1,
                format!("expected 3 numbers (x y z), found {}", nums.len()),
            ));
        }
        out.push(Vec3::new(nums[0], nums[1], nums[2]));
    }
    Ok(out)
}

/// All numbers of a text file, in order (whitespace or `,` separated).
pub(crate) fn read_numbers(path: &Path) -> Result<Vec<f64>> {
    let text = read_text(path)?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("").trim();
        out.extend(numbers(path, i + 1, body)?);
    }
    Ok(out)
}

fn numbers(path: &Path, line: usize, body: &str) -> Result<Vec<f64>> {
    body.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(line_error(path, line, format!("`{t}` is not finite"))),
            Err(_) => Err(line_error(path, line, format!("`{t}` is not a number"))),
        })
        .collect()
}
