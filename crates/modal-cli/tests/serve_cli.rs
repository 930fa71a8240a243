//! `modal serve` as a process: it prints the URL line scripts wait for and serves the page;
//! bad scenes, occupied ports and bad options are one `error:` line and exit 1 or 2.

mod common;

use common::{modal, scratch};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};

fn scene(name: &str) -> String {
    format!("{}/../../examples/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Exit `code`, stderr one `error:` line containing `needle`.
fn fails(args: &[&str], code: i32, needle: &str) {
    let out = modal(args);
    assert_eq!(out.status.code(), Some(code), "modal {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert!(lines.iter().any(|l| l.starts_with("error:") && l.contains(needle)), "{err}");
    if code == 1 {
        assert_eq!(lines.len(), 1, "one line: {err}");
    }
}

#[test]
fn serve_prints_its_url_and_answers() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_modal"))
        .args(["serve", &scene("solid_slide.json"), "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line.trim().strip_prefix("modal serve: ").unwrap_or_else(|| panic!("{line}"));
    let addr = url.trim_start_matches("http://").trim_end_matches('/');
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    write!(s, "GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n").unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    child.kill().unwrap();
    let _ = child.wait();
    assert!(reply.starts_with("HTTP/1.1 200"), "{reply:.200}");
    assert!(reply.contains("<html") || reply.contains("<!doctype") || reply.contains("<!DOCTYPE"));
}

#[test]
fn serve_errors_are_one_line() {
    let dir = scratch("serve", "errors");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"version": 1, "model": {"kind": "shell"}, "keyframes": []}"#).unwrap();
    fails(&["serve", bad.to_str().unwrap(), "--port", "0"], 1, "bad.json");
    fails(&["serve", &scene("nothing.json"), "--port", "0"], 1, "nothing.json");
    fails(&["serve", &scene("solid_slide.json"), "--port", "0", "--fps", "0"], 1, "fps");
    fails(&["serve", &scene("solid_slide.json"), "--host", "not-an-ip"], 2, "not-an-ip");
    // An occupied port.
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    fails(&["serve", &scene("solid_slide.json"), "--port", &port], 1, "cannot listen");
}
