//! `modal serve`: the interactive editor (crate `editor`, routes in docs/editor.md). Parses
//! the arguments, starts the server, prints the URL and serves until interrupted.

use crate::error::{CliError, Result};
use std::net::IpAddr;
use std::path::PathBuf;

/// Arguments of `modal serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// The scene (JSON, version 1, as `modal animate` takes; see docs/cli.md).
    pub scene: PathBuf,
    /// Port to listen on (0: any free port; the URL printed says which).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to bind. Anything but a loopback address lets other machines edit the scene
    /// and read the files of its folder: an explicit opt-in, with a warning.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Frames per second of the samples the page plays.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Keep the preprocess in this file (as `modal animate --preprocessed`).
    #[arg(long, value_name = "FILE.json")]
    pub preprocessed: Option<PathBuf>,
    /// Open the page in the system's browser (xdg-open; open on macOS, explorer on Windows).
    #[arg(long)]
    pub open: bool,
}

/// Run `modal serve`.
pub fn run(args: &ServeArgs) -> Result<()> {
    if let Some(p) = &args.preprocessed {
        spacetime::export::check_folder(p)?;
    }
    let opts = editor::ServeOptions {
        scene: args.scene.clone(),
        host: args.host,
        port: args.port,
        fps: args.fps,
        preprocessed: args.preprocessed.clone(),
    };
    let server = editor::Server::start(opts)?;
    if !args.host.is_loopback() {
        eprintln!(
            "warning: listening on {} — any machine that reaches it can edit this scene and read \
             the files of its folder",
            args.host
        );
    }
    // The one line a script waits for (the browser tests read the port from it).
    println!("modal serve: {}", server.url());
    use std::io::Write;
    std::io::stdout().flush().map_err(|e| CliError::Usage(format!("stdout: {e}")))?;
    if args.open {
        let opener = if cfg!(target_os = "macos") {
            "open"
        } else if cfg!(windows) {
            "explorer"
        } else {
            "xdg-open"
        };
        if let Err(e) = std::process::Command::new(opener).arg(server.url()).spawn() {
            eprintln!("warning: --open: {opener}: {e}; open {} yourself", server.url());
        }
    }
    Ok(server.wait()?)
}
