//! `photonscope serve`: the debugger in a browser. The page shows the render in the
//! middle; clicking a pixel asks the server what `explain` would say, stepping its
//! search asks what `query` would, clicking a photon what `trace` would, and the
//! settings panel re-runs the pipeline.
//!
//! The server is a thin HTTP layer ([axum] over tokio, the Rust ecosystem's default
//! server stack: well kept, with graceful shutdown and request-size limits built in)
//! over the same library functions the commands call; it adds no second
//! implementation of any stage. It is safe by default: it listens on 127.0.0.1 only,
//! refuses foreign Host headers and state-changing requests from other origins
//! ([`guard`]), serves only its embedded page and its API, bounds request bodies,
//! connections and their time ([`accept_loop`]), runs one pipeline at a time on one
//! worker thread ([`worker`]), and refuses a run that would not fit in the memory budget
//! before it starts.

pub mod api;
mod difference;
mod field_schemas;
mod form;
mod guard;
mod kept;
mod memory;
mod overlay;
mod page;
mod png;
mod routes;
mod session;
mod worker;

pub use session::Session;

use crate::cli::ServeArgs;
use axum::extract::DefaultBodyLimit;
use photonscope_core::error::{Error, Result};
use photonscope_core::load::load_scene;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::Arc;
use std::time::Duration;

/// Largest request body accepted (the settings panel sends a few hundred bytes).
pub const MAX_BODY: usize = 16 * 1024;

/// How long a client may take to send a request's headers, and how long a kept-alive
/// connection may wait idle for its next request.
pub const HEADER_TIMEOUT: Duration = Duration::from_secs(10);

/// The longest a connection may stay open, whatever it does (a client that never reads
/// its answer would otherwise hold it for ever).
pub const CONNECTION_LIFETIME: Duration = Duration::from_secs(120);

/// Most connections open at once; fewer when the process may open few files (the cap
/// leaves room below `ulimit -n` for the server's own files).
pub const MAX_CONNECTIONS: usize = 256;

/// Threads of the server's runtime that run blocking work (drawing overlays, answering
/// explain, query and trace): however many requests arrive, no more are made.
pub const BLOCKING_THREADS: usize = 4;

/// Runs `photonscope serve` until Ctrl-C or SIGTERM.
pub fn serve(a: &ServeArgs) -> Result<()> {
    let (scene, file_settings) = load_scene(&a.scene.scene)?;
    let ip = a.host.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    if !ip.is_loopback() {
        eprintln!(
            "photonscope: warning: serving on {ip}: other machines that reach this address can use the debugger (it has no login)"
        );
    }
    let mut session = Session::new(scene, file_settings, a.scene.clone())?;
    session.run_cache = crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?;
    // The first run's settings and memory, checked exactly as `render` checks them:
    // refused here, before the server starts, with exit code 2.
    let settings = session.settings_for(&a.scene)?;
    memory::check(session.scene, &settings, a.scene.budget(), 0)?;
    if let Some(f) = &a.photon_map {
        crate::photon_map::refuse_without_a_map(settings.render.method, "has nothing to replace")?;
        session.other_map = Some(crate::photon_map::read_photon_map(
            f,
            session.scene,
            a.scene.budget(),
            memory::reserved(&settings),
        )?);
    }
    if let Some(i) = &a.image {
        let image = crate::check::image::read_image(i, settings.render.exposure)?;
        let name = i.file_name().map_or_else(
            || i.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        session.image = Some((name, image.frame));
    }
    let session = Arc::new(session);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .max_blocking_threads(BLOCKING_THREADS)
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
    tokio::select! {
        _ = accept_loop(listener, app, connection_cap()) => {},
        _ = stop_signal() => {},
    }
    session.cancel();
    eprintln!("photonscope: stopped");
    Ok(())
}

/// The cap on open connections: [`MAX_CONNECTIONS`], or fewer when the soft limit on
/// open files (`ulimit -n`) leaves less room (32 files are kept for the server itself).
fn connection_cap() -> usize {
    let soft = std::fs::read_to_string("/proc/self/limits")
        .ok()
        .and_then(|t| {
            let line = t.lines().find(|l| l.starts_with("Max open files"))?;
            line["Max open files".len()..]
                .split_whitespace()
                .next()?
                .parse::<usize>()
                .ok()
        });
    match soft {
        Some(n) => MAX_CONNECTIONS.min(n.saturating_sub(32)).max(4),
        None => MAX_CONNECTIONS,
    }
}

/// Accepts connections until the process stops, serving each with hyper's HTTP/1 with
/// the router behind it, within bounds that no client can lift:
///
/// - at most `cap` connections at once: beyond it, a new connection gets a short 503
///   and is closed at once (so a flood of idle connections cannot fill the file table);
/// - [`HEADER_TIMEOUT`] to send a request's headers (a client that sends half of them
///   is dropped), [`guard::BODY_TIMEOUT`] for its body, [`CONNECTION_LIFETIME`] in all;
/// - an accept that fails (no file descriptor left, the kernel out of memory) is retried
///   after a pause that doubles up to a second: the loop neither spins nor ends, and
///   answers again as soon as descriptors are free.
async fn accept_loop(listener: tokio::net::TcpListener, app: axum::Router, cap: usize) {
    use hyper_util::rt::{TokioIo, TokioTimer};
    use tower::ServiceExt;
    let open = Arc::new(tokio::sync::Semaphore::new(cap));
    let mut pause = Duration::from_millis(10);
    let mut said = false;
    loop {
        let (stream, _) = match listener.accept().await {
            Ok(c) => {
                pause = Duration::from_millis(10);
                said = false;
                c
            }
            Err(e) => {
                if !said {
                    eprintln!("photonscope: warning: cannot accept a connection ({e}); retrying");
                    said = true;
                }
                tokio::time::sleep(pause).await;
                pause = (pause * 2).min(Duration::from_secs(1));
                continue;
            }
        };
        let Ok(permit) = open.clone().try_acquire_owned() else {
            // Over the cap: one short answer if the socket takes it now, then close.
            let _ = stream.try_write(
                b"HTTP/1.1 503 Service Unavailable\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: 61\r\n\r\n{\"error\": \"too many connections are open: try again shortly\"}",
            );
            drop(stream);
            continue;
        };
        let reached = stream.local_addr().ok();
        let app = app.clone();
        tokio::spawn(async move {
            let service = hyper::service::service_fn(
                move |mut req: hyper::Request<hyper::body::Incoming>| {
                    if let Some(r) = reached {
                        req.extensions_mut().insert(guard::Reached(r));
                    }
                    app.clone().oneshot(req.map(axum::body::Body::new))
                },
            );
            let mut builder = hyper::server::conn::http1::Builder::new();
            builder
                .timer(TokioTimer::new())
                .header_read_timeout(HEADER_TIMEOUT)
                .max_buf_size(64 * 1024);
            let conn = builder.serve_connection(TokioIo::new(stream), service);
            let _ = tokio::time::timeout(CONNECTION_LIFETIME, conn).await;
            drop(permit);
        });
    }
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
