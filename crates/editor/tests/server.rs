//! The server over real TCP (a raw HTTP/1.1 client, so paths and headers go out exactly as
//! written): the page and 404s, the 413 body limit on every route, `..` and its encodings,
//! DNS-rebinding `Host`s, the scene folder's files (hidden names, symlinks out), bad edits that
//! leave the frames unchanged — and a server that still answers after all of them.

use editor::{ServeOptions, Server};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

struct Reply {
    status: u16,
    head: String,
    body: Vec<u8>,
}

/// Send `head` (request line and headers, without the blank line) and `body`; read to EOF.
fn send(addr: SocketAddr, head: &str, body: &[u8]) -> Reply {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let mut req = format!("{head}\r\nConnection: close\r\n\r\n").into_bytes();
    req.extend_from_slice(body);
    // The server may answer (413) and close before a large body is written: ignore that.
    let _ = s.write_all(&req);
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let split = out.windows(4).position(|w| w == b"\r\n\r\n").expect("a response head");
    let head = String::from_utf8_lossy(&out[..split]).into_owned();
    let status = head.split(' ').nth(1).and_then(|c| c.parse().ok()).expect("a status code");
    Reply { status, head, body: out[split + 4..].to_vec() }
}

fn get(addr: SocketAddr, path: &str) -> Reply {
    send(addr, &format!("GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{}", addr.port()), b"")
}

fn post(addr: SocketAddr, path: &str, body: &[u8]) -> Reply {
    send(
        addr,
        &format!(
            "POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\nContent-Length: {}",
            addr.port(),
            body.len()
        ),
        body,
    )
}

fn status_json(addr: SocketAddr) -> serde_json::Value {
    serde_json::from_slice(&get(addr, "/api/status").body).unwrap()
}

/// A scene folder of our own: the sliding solid, a hidden file, a symlink out of the folder.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("modal-editor-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes");
    for f in ["solid_slide.json", "solid.msh"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    std::fs::write(dir.join(".secret"), "hidden").unwrap();
    std::fs::write(dir.join("sub/note.txt"), "inside").unwrap();
    let outside = std::env::temp_dir().join(format!("modal-editor-outside-{}", std::process::id()));
    std::fs::write(&outside, "outside").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&outside, dir.join("link.txt")).unwrap();
    dir
}

fn start(dir: &Path) -> Server {
    let mut opts = ServeOptions::new(dir.join("solid_slide.json"));
    opts.port = 0;
    let server = Server::start(opts).unwrap();
    let t0 = Instant::now();
    while status_json(server.addr())["state"] != "ready" {
        assert!(t0.elapsed() < Duration::from_secs(120), "preprocess did not finish");
        assert_ne!(status_json(server.addr())["state"], "failed");
        std::thread::sleep(Duration::from_millis(50));
    }
    server
}

#[test]
fn the_server_refuses_what_it_must_and_keeps_answering() {
    let dir = folder("safety");
    let server = start(&dir);
    let a = server.addr();

    // The page itself at /, no redirect; assets; unknown paths 404 (no catch-all).
    let page = get(a, "/");
    assert_eq!(page.status, 200);
    assert!(page.head.to_ascii_lowercase().contains("content-type: text/html"));
    assert!(String::from_utf8_lossy(&page.body).contains("<canvas") || !page.body.is_empty());
    assert_eq!(get(a, "/assets/three/three.core.js").status, 200);
    for p in ["/index.html", "/nothing", "/assets/nothing.js", "/api/nothing", "/api"] {
        assert_eq!(get(a, p).status, 404, "{p}");
    }

    // 413 on every route, the update included, by declared length and by a chunked body.
    let big = vec![b' '; editor::BODY_LIMIT + 1];
    for p in ["/", "/api/update", "/api/status", "/nothing", "/files/solid.msh"] {
        assert_eq!(post(a, p, &big).status, 413, "{p}");
    }
    let mut chunked = format!("{:x}\r\n", big.len()).into_bytes();
    chunked.extend_from_slice(&big);
    chunked.extend_from_slice(b"\r\n0\r\n\r\n");
    let r = send(
        a,
        &format!(
            "POST /api/update HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nTransfer-Encoding: chunked",
            a.port()
        ),
        &chunked,
    );
    assert_eq!(r.status, 413);
    // A chunked body on a route that reads none is refused too.
    let r = send(
        a,
        &format!(
            "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nTransfer-Encoding: chunked",
            a.port()
        ),
        &chunked,
    );
    assert_eq!(r.status, 413, "chunked body on GET");

    // `..` and its encodings, encoded slashes and backslashes: ≥ 400, never a file.
    for p in [
        "/files/../Cargo.toml",
        "/files/%2e%2e/Cargo.toml",
        "/files/%2E%2E/%2e%2e/etc/passwd",
        "/files/.%2e/x",
        "/files/sub/..%2f..%2fx",
        "/files/sub%2f..%2f..%2fx",
        "/files/..%5c..%5cx",
        "/assets/../../Cargo.toml",
        "/%2e%2e/",
    ] {
        let r = get(a, p);
        assert!(r.status >= 400, "{p}: {}", r.status);
        assert!(!String::from_utf8_lossy(&r.body).contains("[package]"), "{p}");
    }
    // The scene's folder: its files, not hidden ones, not symlinks out of it.
    assert_eq!(get(a, "/files/solid_slide.json").status, 200);
    assert_eq!(get(a, "/files/sub/note.txt").body, b"inside");
    assert_eq!(get(a, "/files/.secret").status, 404);
    assert_eq!(get(a, "/files//files/solid_slide.json").status, 404, "the prefix once");
    let link = get(a, "/files/link.txt");
    assert!(link.status >= 400 && link.body != b"outside", "symlink out: {}", link.status);

    // DNS rebinding: another Host is 403; localhost and 127.0.0.1 with our port are fine.
    for host in
        ["evil.example", "evil.example:80", &format!("attacker.test:{}", a.port()), "127.0.0.1:1"]
    {
        let r = send(a, &format!("GET / HTTP/1.1\r\nHost: {host}"), b"");
        assert_eq!(r.status, 403, "{host}");
    }
    let r = send(a, "GET / HTTP/1.0", b"");
    assert_eq!(r.status, 403, "no Host at all");
    // An absolute-form target naming another authority.
    let r =
        send(a, &format!("GET http://evil.example/ HTTP/1.1\r\nHost: 127.0.0.1:{}", a.port()), b"");
    assert_eq!(r.status, 403, "absolute-form target");
    // Another site's page driving the editor (its Host passes, its Origin does not), and an
    // update that is not JSON (what a cross-site form or a no-cors fetch can send).
    let edit = br#"{"stiffness_scale": 0.1}"#;
    for origin in ["http://evil.example", "null", "https://127.0.0.1:1"] {
        let r = send(
            a,
            &format!(
                "POST /api/update HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nOrigin: {origin}\r\nContent-Type: application/json\r\nContent-Length: {}",
                a.port(),
                edit.len()
            ),
            edit,
        );
        assert_eq!(r.status, 403, "Origin {origin}");
    }
    let r = send(
        a,
        &format!(
            "POST /api/update HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: text/plain\r\nContent-Length: {}",
            a.port(),
            edit.len()
        ),
        edit,
    );
    assert_eq!(r.status, 415, "text/plain update");
    let same = format!("http://127.0.0.1:{}", a.port());
    let r = send(
        a,
        &format!("GET /api/status HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nOrigin: {same}", a.port()),
        b"",
    );
    assert_eq!(r.status, 200, "the page's own origin");
    let r = send(a, &format!("GET /api/status HTTP/1.1\r\nHost: localhost:{}", a.port()), b"");
    assert_eq!(r.status, 200);

    // Bad edits: 422 with a readable message, the frames byte for byte as before.
    let frames = get(a, "/api/frames").body;
    let before = status_json(a);
    for (bad, says) in [
        (r#"{"alpha": -1}"#, "negative"),
        (r#"{"alpha": NaN}"#, "line 1"),
        (r#"{"beta": 1e999}"#, "line 1"),
        (r#"{"stiffness_scale": null}"#, "finite"),
        (r#"{"keyframes": [{"id": 1, "time": -5}]}"#, "increase"),
        (r#"{"keyframes": [{"id": 9, "time": 1}]}"#, "no keyframe"),
        (r#"{"keyframes": [{"id": 1, "weight": -1}]}"#, "hard"),
        (r#"{"frobnicate": 1}"#, "frobnicate"),
        ("not json", "line 1"),
    ] {
        let r = post(a, "/api/update", bad.as_bytes());
        assert_eq!(r.status, 422, "{bad}");
        let e: serde_json::Value = serde_json::from_slice(&r.body).unwrap();
        assert!(e["error"].as_str().unwrap().contains(says), "{bad}: {e}");
        assert_eq!(get(a, "/api/frames").body, frames, "{bad} changed the frames");
    }
    let after = status_json(a);
    assert_eq!(after["updates"].as_u64().unwrap(), before["updates"].as_u64().unwrap() + 9);
    assert_eq!(after["rejected"].as_u64().unwrap(), before["rejected"].as_u64().unwrap() + 9);
    assert_eq!(get(a, "/api/frames").body, frames, "the refused Origin and type changed nothing");

    // Still answering: a good edit gives new frames with serial 1, downloads work.
    let r = post(a, "/api/update", br#"{"stiffness_scale": 3.0}"#);
    assert_eq!(r.status, 200);
    assert_eq!(&r.body[..8], b"MODALFR1");
    assert_eq!(u32::from_le_bytes(r.body[16..20].try_into().unwrap()), 1);
    assert_ne!(r.body, frames);
    let glb = get(a, "/api/animation.glb");
    assert_eq!(glb.status, 200);
    assert_eq!(&glb.body[..4], b"glTF");
    let scene: serde_json::Value = serde_json::from_slice(&get(a, "/api/scene.json").body).unwrap();
    assert_eq!(scene["stiffness_scale"], 3.0);
    assert_eq!(scene["mesh"], "solid.msh", "every other field as the file has it");
    server.stop().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_scene_is_an_error_before_anything_listens() {
    let dir = folder("bad");
    std::fs::write(dir.join("bad.json"), r#"{"version": 1, "mesh": "nothing.obj"}"#).unwrap();
    let mut opts = ServeOptions::new(dir.join("bad.json"));
    opts.port = 0;
    let e = Server::start(opts).unwrap_err().to_string();
    assert!(e.contains("bad.json"), "{e}");
    let mut opts = ServeOptions::new(dir.join("solid_slide.json"));
    opts.fps = f64::NAN;
    assert!(Server::start(opts).unwrap_err().to_string().contains("fps"));
    let _ = std::fs::remove_dir_all(&dir);
}
