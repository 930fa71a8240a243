//! The HTTP server of `modal serve` (axum on tokio; routes and messages in docs/editor.md).
//!
//! [`Server::start`] reads and validates the scene (an error before anything listens), binds
//! the address (127.0.0.1 by default), starts the preprocess on its own thread — its stages
//! reported at `GET /api/status`, which the page shows — and serves. Every request first
//! passes one guard (`guard` below): a `Host` that is not the bound address, `localhost` or
//! `127.0.0.1`, an absolute-form target naming another authority, or an `Origin` other than
//! the page's own gets 403 (DNS rebinding, other sites' pages); a body over [`BODY_LIMIT`],
//! declared or chunked, 413; a path with a `.` or `..` segment, an encoded `/` or `\`, or a
//! NUL (raw or percent-encoded) 400. Updates take JSON only (415). The session's routes run
//! on tokio's blocking pool. Nothing but the embedded page and the scene's own folder is
//! served.

use crate::assets;
use crate::edit::Edit;
use crate::error::{Error, Result};
use crate::session::Session;
use axum::Router;
use axum::body::{Body, to_bytes};
use axum::extract::{Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use spacetime::{PreprocessOptions, Scene};
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// The largest request body any route accepts (an edit is a few hundred bytes).
pub const BODY_LIMIT: usize = 1 << 20;

/// The largest scene-folder file `/files/…` serves (a mesh or pose of a big scene fits).
pub const FILE_LIMIT: u64 = 256 << 20;

/// Options of [`Server::start`].
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// The scene file (`modal animate`'s format).
    pub scene: PathBuf,
    /// The address to bind (127.0.0.1 unless the user opts in to another).
    pub host: IpAddr,
    /// The port (0: any free port).
    pub port: u16,
    /// Frames per second of the samples sent to the page.
    pub fps: f64,
    /// Keep the preprocess in this file (`modal animate --preprocessed`): reuse it when it
    /// matches the scene, else compute and write it.
    pub preprocessed: Option<PathBuf>,
}

impl ServeOptions {
    /// Serve `scene` on 127.0.0.1:8080 at 30 frames per second.
    pub fn new(scene: impl Into<PathBuf>) -> ServeOptions {
        ServeOptions {
            scene: scene.into(),
            host: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: 8080,
            fps: 30.0,
            preprocessed: None,
        }
    }
}

/// Where the preprocess is.
enum Phase {
    Preprocessing,
    Ready(Box<Session>),
    Failed(String),
}

/// The preprocess's last report.
#[derive(Default)]
struct Stage {
    name: String,
    done: u64,
    total: u64,
}

struct Shared {
    phase: Mutex<Phase>,
    /// What the status route reports, apart from `phase` (which a long export holds).
    outcome: Mutex<Option<std::result::Result<(), String>>>,
    stage: Mutex<Stage>,
    started: Instant,
    seconds: Mutex<Option<f64>>,
    updates: AtomicU64,
    rejected: AtomicU64,
    /// Seconds of the last accepted update (re-solve and sampling).
    last_update: Mutex<Option<f64>>,
    /// The scene's folder, canonical.
    folder: PathBuf,
    /// Accepted `Host` headers.
    hosts: Vec<String>,
    /// Bound to an unspecified address: any IP literal with the port is accepted too.
    any_ip: bool,
    port: u16,
    dev_dir: Option<PathBuf>,
    stem: String,
}

/// Lock a mutex; a poisoned one (a panic while held, which no code path here allows on user
/// data) is taken as it is rather than failing every later request.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl eigen::Progress for Shared {
    fn report(&self, stage: &str, done: u64, total: u64) {
        let mut s = lock(&self.stage);
        if s.name != stage {
            s.name = stage.to_string();
        }
        s.done = done;
        s.total = total;
    }
}

/// A running server.
#[derive(Debug)]
pub struct Server {
    addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<Result<()>>>,
}

impl Server {
    /// Load the scene, bind, start the preprocess and serve (on threads of its own); returns
    /// once the address is bound.
    pub fn start(opts: ServeOptions) -> Result<Server> {
        if !(opts.fps.is_finite() && opts.fps > 0.0 && opts.fps <= 1000.0) {
            return Err(Error::Option {
                name: "fps",
                reason: format!("{} is not in (0, 1000]", opts.fps),
            });
        }
        let text = std::fs::read_to_string(&opts.scene)
            .map_err(|e| Error::Io { path: opts.scene.clone(), source: e })?;
        let scene = Scene::from_json(&text, &opts.scene)?;
        let parent = match opts.scene.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let folder =
            parent.canonicalize().map_err(|e| Error::Io { path: parent.clone(), source: e })?;
        let listener = std::net::TcpListener::bind((opts.host, opts.port))
            .map_err(|e| Error::Bind { addr: format!("{}:{}", opts.host, opts.port), source: e })?;
        let addr = listener.local_addr().map_err(Error::Server)?;
        listener.set_nonblocking(true).map_err(Error::Server)?;
        let port = addr.port();
        let mut hosts = vec![format!("localhost:{port}"), format!("127.0.0.1:{port}")];
        if !opts.host.is_unspecified() {
            hosts.push(SocketAddr::new(opts.host, port).to_string());
        }
        let shared = Arc::new(Shared {
            phase: Mutex::new(Phase::Preprocessing),
            outcome: Mutex::new(None),
            stage: Mutex::new(Stage::default()),
            started: Instant::now(),
            seconds: Mutex::new(None),
            updates: AtomicU64::new(0),
            rejected: AtomicU64::new(0),
            last_update: Mutex::new(None),
            folder,
            hosts,
            any_ip: opts.host.is_unspecified(),
            port,
            dev_dir: std::env::var_os("MODAL_EDITOR_WEB_DIR").map(PathBuf::from),
            stem: opts
                .scene
                .file_stem()
                .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned()),
        });
        let pre = Arc::clone(&shared);
        let (fps, cache) = (opts.fps, opts.preprocessed.clone());
        std::thread::Builder::new()
            .name("modal-preprocess".into())
            .spawn(move || {
                let run = std::panic::AssertUnwindSafe(|| {
                    preprocess(&pre, scene, &text, fps, cache.as_deref())
                });
                // A bug must not leave the page waiting for a preprocess that died.
                if std::panic::catch_unwind(run).is_err() {
                    publish(
                        &pre,
                        Phase::Failed("the preprocess panicked (a bug: please report it)".into()),
                    );
                }
            })
            .map_err(Error::Server)?;
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let app = router(Arc::clone(&shared));
        let thread = std::thread::Builder::new()
            .name("modal-serve".into())
            .spawn(move || -> Result<()> {
                let rt = tokio::runtime::Builder::new_multi_thread()
                    .worker_threads(2)
                    .enable_all()
                    .build()
                    .map_err(Error::Server)?;
                rt.block_on(async move {
                    let listener =
                        tokio::net::TcpListener::from_std(listener).map_err(Error::Server)?;
                    axum::serve(listener, app)
                        .with_graceful_shutdown(async move {
                            let _ = stopped.await;
                        })
                        .await
                        .map_err(Error::Server)
                })
            })
            .map_err(Error::Server)?;
        Ok(Server { addr, stop: Some(stop), thread: Some(thread) })
    }

    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL (`http://127.0.0.1:PORT/`; an unspecified bind shows 127.0.0.1).
    pub fn url(&self) -> String {
        let ip = if self.addr.ip().is_unspecified() {
            IpAddr::V4(Ipv4Addr::LOCALHOST)
        } else {
            self.addr.ip()
        };
        format!("http://{}/", SocketAddr::new(ip, self.addr.port()))
    }

    /// Serve until the process ends or the server fails.
    pub fn wait(mut self) -> Result<()> {
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(Error::Server(std::io::Error::other("the server thread panicked"))),
            None => Ok(()),
        }
    }

    /// Stop serving (open connections finish) and wait for the server thread.
    pub fn stop(mut self) -> Result<()> {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        self.wait()
    }
}

/// The preprocess thread: Algorithm 1's first phase, then the session.
fn preprocess(shared: &Shared, scene: Scene, text: &str, fps: f64, cache: Option<&Path>) {
    let opts = PreprocessOptions::default();
    let prepared = match cache {
        Some(file) => scene.preprocess_cached(file, &opts, shared).map(|(p, _)| p),
        None => scene.preprocess(&opts, shared),
    };
    let phase = prepared
        .map_err(Error::from)
        .and_then(|p| Session::new(scene, text, p, fps))
        .map_or_else(|e| Phase::Failed(e.to_string()), |s| Phase::Ready(Box::new(s)));
    publish(shared, phase);
}

/// Put the preprocess's outcome where the routes see it.
fn publish(shared: &Shared, phase: Phase) {
    *lock(&shared.seconds) = Some(shared.started.elapsed().as_secs_f64());
    *lock(&shared.outcome) = Some(match &phase {
        Phase::Failed(e) => Err(e.clone()),
        _ => Ok(()),
    });
    *lock(&shared.phase) = phase;
}

fn router(shared: Arc<Shared>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/assets/{*name}", get(page))
        .route("/api/status", get(status))
        .route("/api/scene", get(scene_info))
        .route("/api/mesh", get(mesh))
        .route("/api/frames", get(frames))
        .route("/api/update", post(update))
        .route("/api/animation.glb", get(glb))
        .route("/api/scene.json", get(scene_json))
        .route("/files/{*path}", get(file))
        .fallback(not_found)
        .layer(middleware::from_fn_with_state(Arc::clone(&shared), guard))
        .with_state(shared)
}

/// A response with a status, a content type and bytes; never cached, never sniffed.
fn reply(code: StatusCode, kind: &'static str, body: impl Into<Body>) -> Response {
    let mut r = (code, body.into()).into_response();
    let h = r.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(kind));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    h.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    r
}

/// A JSON error `{"error": message}`.
fn error(code: StatusCode, message: impl std::fmt::Display) -> Response {
    let body = serde_json::json!({ "error": message.to_string() }).to_string();
    reply(code, "application/json", body)
}

fn json(value: &impl serde::Serialize) -> Response {
    match serde_json::to_string(value) {
        Ok(s) => reply(StatusCode::OK, "application/json", s),
        Err(e) => error(StatusCode::INTERNAL_SERVER_ERROR, e),
    }
}

/// Decode `%XX` escapes; `None` for a malformed escape.
fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3)?;
            if !hex.iter().all(u8::is_ascii_hexdigit) {
                return None;
            }
            out.push(u8::from_str_radix(std::str::from_utf8(hex).ok()?, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

/// Why a request path is refused, if it is: a segment `.` or `..` (raw or encoded), an
/// encoded `/`, a `\`, a NUL or a malformed escape.
fn bad_path(path: &str) -> Option<&'static str> {
    for segment in path.split('/') {
        let Some(d) = percent_decode(segment) else {
            return Some("malformed percent-encoding");
        };
        if d == b".." || d == b"." {
            return Some("a path may not contain . or .. segments");
        }
        if d.iter().any(|&c| c == b'/' || c == b'\\' || c == 0) {
            return Some("a path segment may not contain /, \\ or NUL");
        }
    }
    None
}

/// Whether `host` (a `Host` header) names this server.
fn host_allowed(shared: &Shared, host: &str) -> bool {
    let host = host.to_ascii_lowercase();
    if shared.hosts.contains(&host) {
        return true;
    }
    // Bound to 0.0.0.0: an IP literal (no DNS name can be rebound to it) with our port.
    shared.any_ip && host.parse::<SocketAddr>().is_ok_and(|a| a.port() == shared.port)
}

/// Checks every request passes before its route (see the module docs).
async fn guard(State(shared): State<Arc<Shared>>, req: Request, next: Next) -> Response {
    let host = req.headers().get(header::HOST).and_then(|h| h.to_str().ok());
    if !host.is_some_and(|h| host_allowed(&shared, h)) {
        return error(
            StatusCode::FORBIDDEN,
            format!("Host {:?} is not this server's address", host.unwrap_or("")),
        );
    }
    // An absolute-form target (`GET http://other/ HTTP/1.1`) names its own authority.
    if let Some(a) = req.uri().authority()
        && !host_allowed(&shared, a.as_str())
    {
        return error(StatusCode::FORBIDDEN, format!("request target {a} is not this server"));
    }
    // Another site's page (a cross-origin fetch or form, which the browser sends with its
    // Origin) may not drive the editor, even with a Host that passes.
    if let Some(origin) = req.headers().get(header::ORIGIN) {
        let same = origin
            .to_str()
            .ok()
            .and_then(|o| o.strip_prefix("http://"))
            .is_some_and(|h| host_allowed(&shared, h));
        if !same {
            return error(
                StatusCode::FORBIDDEN,
                format!("Origin {origin:?} is not this server's page"),
            );
        }
    }
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > BODY_LIMIT as u64) {
        return error(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("request body over {BODY_LIMIT} bytes"),
        );
    }
    if let Some(why) = bad_path(req.uri().path()) {
        return error(StatusCode::BAD_REQUEST, why);
    }
    // Every body is read here, up to the limit, whatever the route: a chunked body has no
    // declared length to refuse it by.
    let (parts, body) = req.into_parts();
    let Ok(bytes) = to_bytes(body, BODY_LIMIT).await else {
        return error(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("request body over {BODY_LIMIT} bytes"),
        );
    };
    next.run(Request::from_parts(parts, Body::from(bytes))).await
}

async fn not_found() -> Response {
    error(StatusCode::NOT_FOUND, "no such page")
}

/// `/` and `/assets/…`: the embedded files.
async fn page(State(shared): State<Arc<Shared>>, req: Request) -> Response {
    match assets::lookup(req.uri().path(), shared.dev_dir.as_deref()) {
        Some((kind, bytes)) => reply(StatusCode::OK, kind, bytes),
        None => not_found().await,
    }
}

async fn status(State(shared): State<Arc<Shared>>) -> Response {
    let (state, message) = match &*lock(&shared.outcome) {
        None => ("preprocessing", None),
        Some(Ok(())) => ("ready", None),
        Some(Err(e)) => ("failed", Some(e.clone())),
    };
    let stage = lock(&shared.stage);
    let seconds = lock(&shared.seconds).unwrap_or_else(|| shared.started.elapsed().as_secs_f64());
    json(&serde_json::json!({
        "state": state,
        "stage": stage.name,
        "done": stage.done,
        "total": stage.total,
        "seconds": seconds,
        "error": message,
        "updates": shared.updates.load(Ordering::SeqCst),
        "rejected": shared.rejected.load(Ordering::SeqCst),
        "last_update_seconds": *lock(&shared.last_update),
    }))
}

/// Run `f` on the session, or answer 409 while there is none.
fn with_session(shared: &Shared, f: impl FnOnce(&mut Session) -> Response) -> Response {
    match &mut *lock(&shared.phase) {
        Phase::Ready(s) => f(s),
        Phase::Preprocessing => error(StatusCode::CONFLICT, "the preprocess is still running"),
        Phase::Failed(e) => error(StatusCode::CONFLICT, format!("the preprocess failed: {e}")),
    }
}

async fn scene_info(State(shared): State<Arc<Shared>>) -> Response {
    blocking(move || with_session(&shared, |s| json(&s.info()))).await
}

async fn mesh(State(shared): State<Arc<Shared>>) -> Response {
    blocking(move || {
        with_session(&shared, |s| match s.mesh_bytes() {
            Ok(b) => reply(StatusCode::OK, "application/octet-stream", b),
            Err(e) => error(StatusCode::INTERNAL_SERVER_ERROR, e),
        })
    })
    .await
}

async fn frames(State(shared): State<Arc<Shared>>) -> Response {
    blocking(move || {
        with_session(&shared, |s| {
            reply(StatusCode::OK, "application/octet-stream", s.frames_bytes())
        })
    })
    .await
}

async fn update(State(shared): State<Arc<Shared>>, req: Request) -> Response {
    shared.updates.fetch_add(1, Ordering::SeqCst);
    let reject = |r: Response| {
        shared.rejected.fetch_add(1, Ordering::SeqCst);
        r
    };
    // JSON only: a cross-site form or a "simple" fetch cannot send this type without a CORS
    // preflight, which this server never grants.
    let json_type = req
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(';').next().is_some_and(|t| t.trim() == "application/json"));
    if !json_type {
        return reject(error(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "an update is a JSON body with Content-Type: application/json",
        ));
    }
    let bytes = match to_bytes(req.into_body(), BODY_LIMIT).await {
        Ok(b) => b,
        Err(_) => {
            return reject(error(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!("request body over {BODY_LIMIT} bytes"),
            ));
        }
    };
    let edit = match Edit::from_json(&bytes) {
        Ok(e) => e,
        Err(e) => return reject(error(StatusCode::UNPROCESSABLE_ENTITY, e)),
    };
    let job = Arc::clone(&shared);
    let r = blocking(move || {
        with_session(&job, |s| match timed(|| s.apply(&edit)) {
            (Ok(()), seconds) => {
                *lock(&job.last_update) = Some(seconds);
                reply(StatusCode::OK, "application/octet-stream", s.frames_bytes())
            }
            (Err(e), _) => error(StatusCode::UNPROCESSABLE_ENTITY, e),
        })
    })
    .await;
    if r.status().is_success() { r } else { reject(r) }
}

/// `f()` on tokio's blocking pool, so a long solve or export never stalls the workers that
/// answer other requests (the status poll among them).
async fn blocking(f: impl FnOnce() -> Response + Send + 'static) -> Response {
    tokio::task::spawn_blocking(f).await.unwrap_or_else(|e| {
        error(StatusCode::INTERNAL_SERVER_ERROR, format!("the request's task failed: {e}"))
    })
}

/// `f()` and its wall time in seconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64())
}

/// An attachment download named `name`.
fn download(kind: &'static str, name: String, bytes: impl Into<Body>) -> Response {
    let mut r = reply(StatusCode::OK, kind, bytes);
    let value = format!("attachment; filename=\"{}\"", name.replace(['"', '\\'], "_"));
    if let Ok(v) = HeaderValue::from_str(&value) {
        r.headers_mut().insert(header::CONTENT_DISPOSITION, v);
    }
    r
}

async fn glb(State(shared): State<Arc<Shared>>) -> Response {
    let stem = shared.stem.clone();
    blocking(move || {
        with_session(&shared, |s| match s.glb() {
            Ok(b) => download("model/gltf-binary", format!("{stem}.glb"), b),
            Err(e) => error(StatusCode::UNPROCESSABLE_ENTITY, e),
        })
    })
    .await
}

async fn scene_json(State(shared): State<Arc<Shared>>) -> Response {
    let stem = shared.stem.clone();
    blocking(move || {
        with_session(&shared, |s| match s.scene_json() {
            Ok(text) => download("application/json", format!("{stem}-edited.json"), text),
            Err(e) => error(StatusCode::INTERNAL_SERVER_ERROR, e),
        })
    })
    .await
}

/// The content type of a scene-folder file, by extension.
fn file_kind(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("json") => "application/json",
        Some("txt" | "obj" | "off" | "msh" | "ply" | "md") => "text/plain; charset=utf-8",
        Some("png") => "image/png",
        Some("glb") => "model/gltf-binary",
        _ => "application/octet-stream",
    }
}

/// `/files/PATH`: a regular file inside the scene's folder (hidden names refused, symlinks
/// followed only when they stay inside).
async fn file(State(shared): State<Arc<Shared>>, req: Request) -> Response {
    let Some(raw) = req.uri().path().strip_prefix("/files/") else {
        return not_found().await;
    };
    let mut rel = PathBuf::new();
    for segment in raw.split('/').filter(|s| !s.is_empty()) {
        let Some(Ok(name)) = percent_decode(segment).map(String::from_utf8) else {
            return error(StatusCode::BAD_REQUEST, "a file name must be UTF-8");
        };
        if name.starts_with('.') {
            return error(StatusCode::NOT_FOUND, "no such file");
        }
        rel.push(name);
    }
    let Ok(path) = shared.folder.join(&rel).canonicalize() else {
        return error(StatusCode::NOT_FOUND, "no such file");
    };
    if !path.starts_with(&shared.folder) {
        return error(StatusCode::FORBIDDEN, "outside the scene's folder");
    }
    match tokio::fs::metadata(&path).await {
        Ok(m) if m.is_file() && m.len() <= FILE_LIMIT => {}
        Ok(m) if m.is_file() => {
            return error(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!("{} bytes: the editor serves files up to {FILE_LIMIT} bytes", m.len()),
            );
        }
        _ => return error(StatusCode::NOT_FOUND, "no such file"),
    }
    match tokio::fs::read(&path).await {
        Ok(b) => reply(StatusCode::OK, file_kind(&path), b),
        Err(e) => error(StatusCode::INTERNAL_SERVER_ERROR, e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_segments_and_their_encodings_are_refused() {
        for p in [
            "/files/../x",
            "/files/%2e%2e/x",
            "/files/%2E%2e/x",
            "/files/.%2e/x",
            "/files/a%2f..%2fb",
            "/files/a%5cb",
            "/files/%00",
            "/files/%zz",
            "/files/./a",
        ] {
            assert!(bad_path(p).is_some(), "{p}");
        }
        for p in ["/", "/files/walker.msh", "/files/a%20b.txt", "/assets/three/three.core.js"] {
            assert!(bad_path(p).is_none(), "{p}");
        }
    }
}
