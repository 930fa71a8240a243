//! The CLI's error type and the one-line rendering of an error chain.

use std::fmt::Write as _;

/// Everything a command can fail with. Usage errors never get here: clap reports them itself
/// (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Reading, validating, generating or writing a mesh failed.
    #[error(transparent)]
    Mesh(#[from] mesh_core::Error),
    /// An operator error.
    #[error(transparent)]
    Spectral(#[from] spectral::Error),
    /// An eigensolver error (no convergence, singular mass, a missed pair, …).
    #[error(transparent)]
    Eigen(#[from] eigen::Error),
    /// A Jacobi-operator or index error (non-manifold mesh, methods that disagree, …).
    #[error(transparent)]
    Cmc(#[from] cmc::Error),
    /// A wiggly-spline input or solve error (bad knots, values, parameters, soft constraints).
    #[error(transparent)]
    Wiggly(#[from] wiggly::Error),
    /// A deformation-energy, constraint or vibration-mode error.
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// A curvature, feature-graph or patch-layout error (non-manifold, no flat region, …).
    #[error(transparent)]
    Patchlayout(#[from] patchlayout::Error),
    /// An error of the spacetime crate (scenes, animation, export).
    #[error(transparent)]
    Spacetime(#[from] spacetime::Error),
    /// From `editor` (`modal serve`).
    #[error(transparent)]
    Editor(#[from] editor::Error),
    /// Arguments that parse but do not fit together (exit code 2, like clap's usage errors).
    #[error("{0}")]
    Usage(String),
    /// Writing to standard output failed.
    #[error("writing to standard output")]
    Stdout(#[source] std::io::Error),
    /// Serialising the JSON output failed.
    #[error("serialising JSON output")]
    Json(#[source] serde_json::Error),
}

impl CliError {
    /// True when standard output was closed by the reader (for example `modal info m.obj | head`):
    /// not an error worth reporting.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, CliError::Stdout(e) if e.kind() == std::io::ErrorKind::BrokenPipe)
    }

    /// The error and all of its sources on one line, joined by `": "`. A source whose text the
    /// message already ends with (errors that print their source themselves) is not repeated,
    /// and line breaks inside messages are replaced by spaces so the result is exactly one line.
    pub fn chain_message(&self) -> String {
        let mut out = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(e) = source {
            let text = e.to_string();
            if !out.ends_with(&text) {
                let _ = write!(out, ": {text}");
            }
            source = e.source();
        }
        out.replace(['\n', '\r'], " ")
    }
}

/// Result alias of the CLI.
pub type Result<T, E = CliError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_is_joined_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = CliError::Stdout(io);
        assert_eq!(e.chain_message(), "writing to standard output: no such file");
        let inner = mesh_core::Error::Empty { kind: "triangle" };
        let e = CliError::Mesh(inner.in_file("m.obj"));
        assert_eq!(e.chain_message(), "m.obj: the mesh has no triangles");
    }
}
