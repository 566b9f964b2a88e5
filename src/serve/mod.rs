//! `photonscope serve`: the debugger in a browser. The page shows the render in the
//! middle; clicking a pixel asks the server what `explain` would say, stepping its
//! search asks what `query` would, clicking a photon what `trace` would, and the
//! settings panel re-runs the pipeline.
//!
//! The server is a thin HTTP layer ([axum] over tokio, the Rust ecosystem's default
//! server stack: well kept, with graceful shutdown and request-size limits built in)
//! over the same library functions the commands call; it adds no second
//! implementation of any stage. It is safe by default: it listens on 127.0.0.1 only,
//! refuses foreign Host headers, serves only its embedded page and its API, bounds
//! request bodies, and refuses a run that would not fit in memory before it starts.

pub mod api;
mod form;
mod guard;
mod memory;
mod overlay;
mod page;
mod routes;
mod session;

pub use memory::estimate as memory_estimate;
pub use session::Session;

use crate::cli::ServeArgs;
use crate::error::{Error, Result};
use crate::scene::load_scene;
use axum::extract::DefaultBodyLimit;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::Arc;

/// Largest request body accepted (the settings panel sends a few hundred bytes).
pub const MAX_BODY: usize = 16 * 1024;

/// Runs `photonscope serve` until Ctrl-C or SIGTERM.
pub fn serve(a: &ServeArgs) -> Result<()> {
    let (scene, file_settings) = load_scene(&a.scene.scene)?;
    let ip = a.host.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    if !ip.is_loopback() {
        eprintln!(
            "photonscope: warning: serving on {ip}: other machines that reach this address can use the debugger (it has no login)"
        );
    }
    let session = Arc::new(Session::new(scene, file_settings, a.scene.clone())?);
    memory::check(&session.settings_for(&a.scene))?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| Error::input(format!("cannot start the server's runtime: {e}")))?;
    rt.block_on(run(session, SocketAddr::new(ip, a.port), a.open))
}

/// Binds, prints the URL as the first line on stdout, starts the first run and serves
/// until a stop signal.
async fn run(session: Arc<Session>, addr: SocketAddr, open: bool) -> Result<()> {
    let listener = tokio::net::TcpListener::bind(addr)
        .await
        .map_err(|e| Error::input(format!("cannot listen on {addr}: {e}")))?;
    let bound = listener
        .local_addr()
        .map_err(|e| Error::input(format!("cannot read the address listened on: {e}")))?;
    let url = format!("http://{}/", guard::allowed_hosts(bound)[0]);
    println!(
        "photonscope: serving {} at {url}",
        session.base.scene.display()
    );
    session.start(session.base.clone())?;
    if open {
        open_browser(&url);
    }
    let app = routes::router(session.clone())
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .layer(axum::middleware::from_fn_with_state(
            Arc::new(guard::allowed_hosts(bound)),
            guard::host_check,
        ));
    axum::serve(listener, app)
        .with_graceful_shutdown(stop_signal())
        .await
        .map_err(|e| Error::input(format!("the server stopped: {e}")))?;
    session.cancel();
    eprintln!("photonscope: stopped");
    Ok(())
}

/// Resolves at Ctrl-C (SIGINT) or SIGTERM.
async fn stop_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}

/// Opens `url` in the system's browser, where there is one; says so when there is not.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(opener)
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        eprintln!("photonscope: note: cannot open a browser ({opener}: {e}); open {url} yourself");
    }
}
