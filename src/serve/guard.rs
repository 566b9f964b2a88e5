//! Refusing requests that a local debugger should never answer, before any route sees
//! them, and putting the safety headers on every answer.
//!
//! - **Host.** A Host header must name this server: a loopback name (`localhost`,
//!   `127.0.0.1`, `[::1]`), the address it was started on, or the address the request's
//!   connection reached (with `--host 0.0.0.0`, each of the machine's addresses). A page
//!   elsewhere that renamed its own host to this machine's address (DNS rebinding)
//!   sends its own name and gets 403.
//! - **Same origin for what changes state.** Any request other than GET and HEAD (a
//!   POST starts a run and cancels the one in progress) must come from the debugger's
//!   own page: an `Origin` header equal to `http://` and the Host (or, without an
//!   Origin, `Sec-Fetch-Site: same-origin`) and a body sent as
//!   `Content-Type: application/json`. A form or a `fetch` from another site sends its
//!   own origin, or `null`, and gets 403; a plain form's content type cannot be JSON
//!   without a preflight that this server never grants. GETs change nothing.
//! - **Bounded bodies.** A declared Content-Length over [`super::MAX_BODY`] gets 413 at
//!   once, without waiting for the body; a body that is not complete within
//!   [`BODY_TIMEOUT`] gets 408.

use super::routes::Refusal;
use super::MAX_BODY;
use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::time::Duration;

/// How long a request body may take to arrive, once its headers have.
pub const BODY_TIMEOUT: Duration = Duration::from_secs(10);

/// The local address a request's connection reached, put into the request's
/// extensions by the accept loop.
#[derive(Clone, Copy, Debug)]
pub struct Reached(pub SocketAddr);

/// `ADDRESS:PORT` as a Host header writes it (IPv6 in brackets).
fn host_of(ip: IpAddr, port: u16) -> String {
    match ip {
        IpAddr::V4(ip) => format!("{ip}:{port}"),
        IpAddr::V6(ip) => match ip.to_ipv4_mapped() {
            Some(v4) => format!("{v4}:{port}"),
            None => format!("[{ip}]:{port}"),
        },
    }
}

/// The Host header values accepted whatever the connection: the address listened on,
/// the loopback names and, when listening on every address (`0.0.0.0` or `::`), each
/// of the machine's own addresses. The first is the one the URL is printed with.
pub fn allowed_hosts(addr: SocketAddr) -> Vec<String> {
    let own = if addr.ip().is_unspecified() {
        machine_addresses()
    } else {
        Vec::new()
    };
    hosts_for(addr, &own)
}

/// [`allowed_hosts`] with the machine's addresses given.
fn hosts_for(addr: SocketAddr, machine: &[IpAddr]) -> Vec<String> {
    let port = addr.port();
    let mut v = Vec::new();
    if addr.ip().is_unspecified() {
        // Listening everywhere: the URL printed is the loopback one.
        v.push(format!("127.0.0.1:{port}"));
    }
    v.push(host_of(addr.ip(), port));
    for ip in machine {
        let h = host_of(*ip, port);
        if !v.contains(&h) {
            v.push(h);
        }
    }
    for h in [
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        format!("[::1]:{port}"),
    ] {
        if !v.contains(&h) {
            v.push(h);
        }
    }
    v
}

/// The machine's own addresses, read from the kernel's tables: the IPv4 addresses that
/// /proc/net/fib_trie routes as `host LOCAL`, and the IPv6 ones of /proc/net/if_inet6.
/// Empty where those files cannot be read; the address a connection reached is
/// accepted anyway (see [`host_ok`]).
fn machine_addresses() -> Vec<IpAddr> {
    let v4 = std::fs::read_to_string("/proc/net/fib_trie").unwrap_or_default();
    let v6 = std::fs::read_to_string("/proc/net/if_inet6").unwrap_or_default();
    parse_machine_addresses(&v4, &v6)
}

/// The addresses in the text of /proc/net/fib_trie and /proc/net/if_inet6.
fn parse_machine_addresses(fib_trie: &str, if_inet6: &str) -> Vec<IpAddr> {
    let mut out: Vec<IpAddr> = Vec::new();
    let mut last: Option<IpAddr> = None;
    for line in fib_trie.lines() {
        let t = line.trim();
        if let Some(ip) = t.strip_prefix("|-- ") {
            last = ip.trim().parse().ok();
        } else if t.ends_with("host LOCAL") {
            if let Some(ip) = last.take() {
                if !out.contains(&ip) {
                    out.push(ip);
                }
            }
        }
    }
    for line in if_inet6.lines() {
        let hex = line.split_whitespace().next().unwrap_or("");
        if hex.len() != 32 {
            continue;
        }
        let mut bytes = [0u8; 16];
        let ok = (0..16).all(|i| match u8::from_str_radix(&hex[2 * i..2 * i + 2], 16) {
            Ok(b) => {
                bytes[i] = b;
                true
            }
            Err(_) => false,
        });
        if ok {
            let ip = IpAddr::V6(std::net::Ipv6Addr::from(bytes));
            if !out.contains(&ip) {
                out.push(ip);
            }
        }
    }
    out
}

/// Whether `host` names this server for a request whose connection reached `reached`.
fn host_ok(allowed: &[String], reached: Option<SocketAddr>, host: &str) -> bool {
    allowed.iter().any(|a| a.eq_ignore_ascii_case(host))
        || reached.is_some_and(|r| host_of(r.ip(), r.port()).eq_ignore_ascii_case(host))
}

/// One line for a header value in a message: lossy, control characters escaped, at most
/// 80 characters.
fn shown(v: &HeaderValue) -> String {
    let s: String = String::from_utf8_lossy(v.as_bytes())
        .chars()
        .take(80)
        .collect();
    format!("`{}`", s.escape_debug())
}

/// Why a request that would change state is not from the debugger's own page, if it
/// is not.
fn cross_origin(headers: &HeaderMap, host: &str) -> Option<String> {
    let own = format!("http://{host}");
    let site = headers
        .get("sec-fetch-site")
        .map(|v| String::from_utf8_lossy(v.as_bytes()).to_ascii_lowercase());
    if let Some(site) = &site {
        if site != "same-origin" {
            return Some(format!(
                "the browser says this request comes from another site (Sec-Fetch-Site: {}): refused, as only the debugger's own page may start or cancel runs (cross-site request forgery)",
                site.escape_debug()
            ));
        }
    }
    match headers.get(header::ORIGIN) {
        Some(o) if o.as_bytes().eq_ignore_ascii_case(b"null") => Some(
            "the Origin header is `null` (a sandboxed page, a local file or a redirect): refused, as only the debugger's own page may start or cancel runs (cross-site request forgery)".to_string(),
        ),
        Some(o) if !o.as_bytes().eq_ignore_ascii_case(own.as_bytes()) => Some(format!(
            "the Origin {} is not this debugger's page ({own}): refused, as a page elsewhere must not start or cancel runs (cross-site request forgery)",
            shown(o)
        )),
        Some(_) => None,
        None if site.is_some() => None,
        None => Some(format!(
            "the request has no Origin header (nor Sec-Fetch-Site: same-origin): refused, as only the debugger's own page ({own}) may start or cancel runs"
        )),
    }
}

/// Why the body's content type is not JSON, if it is not.
fn not_json(headers: &HeaderMap) -> Option<String> {
    let Some(ct) = headers.get(header::CONTENT_TYPE) else {
        return Some(
            "the request has no Content-Type: send the body as Content-Type: application/json"
                .into(),
        );
    };
    let media = String::from_utf8_lossy(ct.as_bytes());
    let media = media.split(';').next().unwrap_or("").trim();
    (!media.eq_ignore_ascii_case("application/json")).then(|| {
        format!(
            "the body's Content-Type is {}: send it as Content-Type: application/json",
            shown(ct)
        )
    })
}

/// An answer that also closes the connection (its request body may not have been read).
fn refuse_and_close(status: StatusCode, message: String) -> Response {
    let mut res = Refusal(status, message).into_response();
    res.headers_mut()
        .insert(header::CONNECTION, HeaderValue::from_static("close"));
    res
}

/// The checks of a request that may change state (every method but GET and HEAD): its
/// body read in full (within the limits), or the refusal.
async fn checked_body(req: Request, host: &str) -> Result<Request, Response> {
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .map(|v| v.trim().parse::<u64>());
    match declared {
        Some(Ok(n)) if n > MAX_BODY as u64 => {
            return Err(refuse_and_close(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!("the body is {n} bytes, more than the limit of {MAX_BODY} bytes"),
            ))
        }
        Some(Err(_)) => {
            return Err(refuse_and_close(
                StatusCode::BAD_REQUEST,
                "the Content-Length header is not a number".into(),
            ))
        }
        _ => {}
    }
    if let Some(why) = cross_origin(req.headers(), host) {
        return Err(refuse_and_close(StatusCode::FORBIDDEN, why));
    }
    if let Some(why) = not_json(req.headers()) {
        return Err(refuse_and_close(StatusCode::UNSUPPORTED_MEDIA_TYPE, why));
    }
    let (parts, body) = req.into_parts();
    match tokio::time::timeout(BODY_TIMEOUT, axum::body::to_bytes(body, MAX_BODY)).await {
        Err(_) => Err(refuse_and_close(
            StatusCode::REQUEST_TIMEOUT,
            format!(
                "the body did not arrive within {} seconds",
                BODY_TIMEOUT.as_secs()
            ),
        )),
        Ok(Err(_)) => Err(refuse_and_close(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("the body is larger than the limit of {MAX_BODY} bytes, or was cut short"),
        )),
        Ok(Ok(bytes)) => Ok(Request::from_parts(parts, Body::from(bytes))),
    }
}

/// Middleware: the Host check, the same-origin and body checks of requests that change
/// state, then the answer with its safety headers.
pub async fn host_check(
    State(allowed): State<Arc<Vec<String>>>,
    req: Request,
    next: Next,
) -> Response {
    let host = req
        .headers()
        .get(header::HOST)
        .map(|h| String::from_utf8_lossy(h.as_bytes()).to_string());
    let reached = req.extensions().get::<Reached>().map(|r| r.0);
    let ok = host
        .as_deref()
        .is_some_and(|h| host_ok(&allowed, reached, h));
    let mut res = match host {
        Some(h) if ok => {
            if req.method() == Method::GET || req.method() == Method::HEAD {
                next.run(req).await
            } else {
                match checked_body(req, &h).await {
                    Ok(req) => next.run(req).await,
                    Err(refused) => refused,
                }
            }
        }
        host => refuse_and_close(
            StatusCode::FORBIDDEN,
            format!(
                "the Host header {} is not an address this debugger serves ({}): refused, as a page elsewhere could be reaching it through a renamed address (DNS rebinding)",
                host.map_or("(none)".to_string(), |h| format!(
                    "`{}`",
                    h.chars().take(80).collect::<String>().escape_debug()
                )),
                allowed[0]
            ),
        ),
    };
    let h = res.headers_mut();
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(
            "default-src 'self'; img-src 'self' blob: data:; frame-ancestors 'none'",
        ),
    );
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(pairs: &[(&'static str, &'static str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.insert(*k, HeaderValue::from_static(v));
        }
        h
    }

    #[test]
    fn only_the_own_origin_may_change_state() {
        let host = "127.0.0.1:7878";
        assert!(cross_origin(&headers(&[("origin", "http://127.0.0.1:7878")]), host).is_none());
        assert!(cross_origin(&headers(&[("sec-fetch-site", "same-origin")]), host).is_none());
        for bad in [
            headers(&[("origin", "http://evil.example")]),
            headers(&[("origin", "null")]),
            headers(&[("origin", "http://127.0.0.1:7879")]),
            headers(&[]),
            headers(&[
                ("origin", "http://127.0.0.1:7878"),
                ("sec-fetch-site", "cross-site"),
            ]),
        ] {
            let why = cross_origin(&bad, host).expect("refused");
            assert!(!why.contains('\n'), "{why}");
        }
        assert!(not_json(&headers(&[(
            "content-type",
            "application/json; charset=utf-8"
        )]))
        .is_none());
        assert!(not_json(&headers(&[("content-type", "text/plain")])).is_some());
        assert!(not_json(&headers(&[])).is_some());
    }

    #[test]
    fn hosts_are_the_loopback_names_and_the_addresses_listened_on() {
        let any: SocketAddr = "0.0.0.0:8000".parse().unwrap();
        let allowed = allowed_hosts(any);
        assert_eq!(allowed[0], "127.0.0.1:8000");
        let reached: SocketAddr = "192.168.1.20:8000".parse().unwrap();
        for h in [
            "127.0.0.1:8000",
            "localhost:8000",
            "LOCALHOST:8000",
            "[::1]:8000",
            "0.0.0.0:8000",
            "192.168.1.20:8000",
        ] {
            assert!(host_ok(&allowed, Some(reached), h), "{h}");
        }
        for h in [
            "evil.example:8000",
            "192.168.1.21:8000",
            "127.0.0.1:8001",
            "",
        ] {
            assert!(!host_ok(&allowed, Some(reached), h), "{h}");
        }
    }

    #[test]
    fn listening_everywhere_accepts_each_of_the_machines_addresses_over_any_connection() {
        let fib = "Main:\n  +-- 0.0.0.0/0 3 0 5\n     |-- 0.0.0.0\n        /0 universe UNICAST\n\
                   |-- 127.0.0.1\n              /32 host LOCAL\n\
                   |-- 192.0.2.0\n              /24 link UNICAST\n\
                   |-- 192.0.2.2\n              /32 host LOCAL\n\
                   |-- 192.0.2.255\n           /32 link BROADCAST\n\
                   Local:\n           |-- 192.0.2.2\n              /32 host LOCAL\n";
        let v6 = "fd000000000000000000000000000002 04 40 00 82     eth0\n\
                  00000000000000000000000000000001 01 80 10 80       lo\n";
        let own = parse_machine_addresses(fib, v6);
        let want: Vec<IpAddr> = ["127.0.0.1", "192.0.2.2", "fd00::2", "::1"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(own, want);
        let allowed = hosts_for("0.0.0.0:8000".parse().unwrap(), &own);
        // A request that reached the loopback address but names the machine's own
        // address (a proxy, or curl with -H Host) is this server too.
        let reached: SocketAddr = "127.0.0.1:8000".parse().unwrap();
        for h in ["192.0.2.2:8000", "[fd00::2]:8000", "127.0.0.1:8000"] {
            assert!(host_ok(&allowed, Some(reached), h), "{h}");
        }
        for h in ["192.0.2.255:8000", "192.0.2.0:8000", "evil.example:8000"] {
            assert!(!host_ok(&allowed, Some(reached), h), "{h}");
        }
        // Listening on one address accepts only that one and the loopback names.
        let one = hosts_for("192.0.2.2:8000".parse().unwrap(), &[]);
        assert!(!host_ok(
            &one,
            Some("192.0.2.2:8000".parse().unwrap()),
            "[fd00::2]:8000"
        ));
    }
}
