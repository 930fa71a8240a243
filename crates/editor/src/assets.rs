//! The page and its assets, embedded in the binary (`include_bytes!`) so `modal serve` works
//! offline and serves nothing it was not built with. three.js 0.187.0 is vendored unmodified
//! in `web/three/` with its MIT licence. For work on the page, `MODAL_EDITOR_WEB_DIR=DIR`
//! makes the server read the same names from `DIR` at each request instead (the names are
//! still only these).

/// `(URL path, file under web/, content type, bytes)`.
type Asset = (&'static str, &'static str, &'static str, &'static [u8]);

const JS: &str = "text/javascript; charset=utf-8";

/// Every file the server has.
pub const ASSETS: &[Asset] = &[
    ("/", "index.html", "text/html; charset=utf-8", include_bytes!("../web/index.html")),
    ("/assets/editor.js", "editor.js", JS, include_bytes!("../web/editor.js")),
    (
        "/assets/editor.css",
        "editor.css",
        "text/css; charset=utf-8",
        include_bytes!("../web/editor.css"),
    ),
    (
        "/assets/three/three.module.js",
        "three/three.module.js",
        JS,
        include_bytes!("../web/three/three.module.js"),
    ),
    (
        "/assets/three/three.core.js",
        "three/three.core.js",
        JS,
        include_bytes!("../web/three/three.core.js"),
    ),
    (
        "/assets/three/OrbitControls.js",
        "three/OrbitControls.js",
        JS,
        include_bytes!("../web/three/OrbitControls.js"),
    ),
    (
        "/assets/three/LICENSE",
        "three/LICENSE",
        "text/plain; charset=utf-8",
        include_bytes!("../web/three/LICENSE"),
    ),
];

/// The asset at URL path `path`: its content type and bytes (from `dev_dir` when given).
pub fn lookup(path: &str, dev_dir: Option<&std::path::Path>) -> Option<(&'static str, Vec<u8>)> {
    let &(_, file, kind, bytes) = ASSETS.iter().find(|a| a.0 == path)?;
    match dev_dir {
        Some(dir) => std::fs::read(dir.join(file)).ok().map(|b| (kind, b)),
        None => Some((kind, bytes.to_vec())),
    }
}
