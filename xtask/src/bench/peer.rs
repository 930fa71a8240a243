//! The Python peers of `xtask/peers/`: their environment (`target/peer-venv`, made by
//! `setup.sh`) and running one script that prints a JSON object.

use crate::fixtures::BoxError;
use crate::paths;
use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Command;

/// A ready peer environment.
pub struct PeerEnv {
    python: PathBuf,
}

impl PeerEnv {
    /// The environment: created when `requested` (`--peer`), reused when it already exists,
    /// `None` otherwise.
    pub fn get(requested: bool) -> Result<Option<PeerEnv>, BoxError> {
        let venv = paths::target_dir().join("peer-venv");
        let python = venv.join("bin").join("python");
        if requested {
            let setup = paths::peers_dir().join("setup.sh");
            eprintln!("bench: setting up the peer environment in {}", venv.display());
            let status = Command::new("bash").arg(&setup).arg(&venv).status()?;
            if !status.success() {
                return Err(format!("{} failed ({status})", setup.display()).into());
            }
        } else if !python.exists() {
            return Ok(None);
        }
        Ok(Some(PeerEnv { python }))
    }
}

/// Run `script` (a file of `xtask/peers/`) with one BLAS/OpenMP thread and parse its JSON.
/// `OPENBLAS_CORETYPE` and `OPENBLAS_L2_SIZE` are removed for this command only: some build
/// machines set them to work around old OpenBLAS builds, and they slow a current numpy down.
pub fn run_json(
    env: &PeerEnv,
    script: &str,
    args: &[&OsStr],
) -> Result<serde_json::Value, BoxError> {
    run_json_threads(env, script, args, 1)
}

/// [`run_json`] with `threads` BLAS/OpenMP threads (for a multi-thread figure beside ours).
pub fn run_json_threads(
    env: &PeerEnv,
    script: &str,
    args: &[&OsStr],
    threads: usize,
) -> Result<serde_json::Value, BoxError> {
    run_with_threads(env, &paths::peers_dir().join(script), args, threads)
}

fn run_with_threads(
    env: &PeerEnv,
    path: &std::path::Path,
    args: &[&OsStr],
    threads: usize,
) -> Result<serde_json::Value, BoxError> {
    let script = path.display();
    let threads = threads.to_string();
    let output = Command::new(&env.python)
        .arg(path)
        .args(args)
        .env("OMP_NUM_THREADS", &threads)
        .env("OPENBLAS_NUM_THREADS", &threads)
        .env("MKL_NUM_THREADS", &threads)
        .env_remove("OPENBLAS_CORETYPE")
        .env_remove("OPENBLAS_L2_SIZE")
        .output()?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr.lines().last().unwrap_or("").to_string();
        return Err(format!("{script} exited with {}: {last}", output.status).into());
    }
    Ok(serde_json::from_slice(&output.stdout)?)
}
