//! Helpers shared by the CLI integration tests: scratch folders and running the built binary.
#![allow(dead_code)] // each test file uses a subset

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh folder under the system temp dir, unique to this test process, file and test.
pub fn scratch(prefix: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("modal-{prefix}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `modal` with `args`.
pub fn modal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_modal")).args(args).output().unwrap()
}

/// Run `modal`, assert success, parse stdout as JSON.
pub fn ok_json(args: &[&str]) -> Value {
    let out = modal(args);
    assert!(out.status.success(), "modal {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}
