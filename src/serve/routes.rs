//! The HTTP routes: the embedded page and the API. Every answer comes from a library
//! function that a command also calls — `explain`, `trace` and `query` JSON from
//! [`photonscope_inspect::answers`], overlays from `dump`'s pictures — so the API adds no
//! second implementation of any stage. No route reads a file: the page is compiled in
//! and the scene is the one given on the command line.

use super::api::{ErrorAnswer, InfoAnswer, PhotonAt, RefusedFields, Started, StatusAnswer};
use super::form;
use super::overlay::{self, MAX_DEPTH, VIEW_PICTURES};
use super::page;
use super::session::{Finished, Session};
use axum::body::{Body, Bytes};
use axum::extract::{Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use photonscope_core::error::Error;
use photonscope_core::photon::MapKind;
use photonscope_inspect::answers::{explain_json, query_json, trace_json, QueryAt, TraceWhat};
use photonscope_inspect::query::SearchOrder;
use photonscope_inspect::values::to_text;
use serde_json::Value;
use std::collections::HashMap;
use std::sync::Arc;

/// The query string's parameters.
type Params = Query<HashMap<String, String>>;

/// An answer that is not a success: a status and a one-line message, sent as one line
/// of JSON, `{"error":"…"}` (api-error.schema.json; a line break in the message is
/// escaped as JSON escapes it).
pub struct Refusal(pub StatusCode, pub String);

impl IntoResponse for Refusal {
    fn into_response(self) -> Response {
        let mut body = serde_json::to_string(&ErrorAnswer { error: self.1 })
            .unwrap_or_else(|_| r#"{"error":"the refusal could not be encoded"}"#.into());
        body.push('\n');
        (
            self.0,
            [(header::CONTENT_TYPE, "application/json; charset=utf-8")],
            body,
        )
            .into_response()
    }
}

impl From<Error> for Refusal {
    fn from(e: Error) -> Self {
        Refusal(StatusCode::BAD_REQUEST, e.to_string())
    }
}

type Answer = Result<Response, Refusal>;

fn bad(message: impl Into<String>) -> Refusal {
    Refusal(StatusCode::BAD_REQUEST, message.into())
}

fn json_text(text: String) -> Response {
    (
        [(header::CONTENT_TYPE, "application/json; charset=utf-8")],
        text,
    )
        .into_response()
}

fn png(bytes: Vec<u8>) -> Response {
    ([(header::CONTENT_TYPE, "image/png")], bytes).into_response()
}

/// The router of a session.
pub fn router(session: Arc<Session>) -> Router {
    Router::new()
        .route("/", get(|| async { page::INDEX.response() }))
        .route("/app.js", get(|| async { page::SCRIPT.response() }))
        .route("/style.css", get(|| async { page::STYLE.response() }))
        .route("/api/info", get(info))
        .route("/api/status", get(status))
        .route("/api/render.png", get(render_png))
        .route("/api/radiance", get(radiance))
        .route("/api/overlay.png", get(overlay_png))
        .route("/api/overlay.json", get(overlay_json))
        .route("/api/difference.png", get(difference_png))
        .route("/api/difference.json", get(difference_json))
        .route("/api/explain", get(explain))
        .route("/api/trace", get(trace))
        .route("/api/query", get(query))
        .route("/api/gather.png", get(gather_png))
        .route("/api/path.png", get(path_png))
        .route("/api/gather.json", get(gather_json))
        .route("/api/path.json", get(path_json))
        .route("/api/photon-at", get(photon_at))
        .route("/api/step.png", get(step_png))
        .route("/api/final-gather.png", get(final_gather_png))
        .route("/api/step.json", get(step_json))
        .route("/api/render", post(rerender))
        // After every route: it answers each route's other methods (axum adds the
        // route's methods in an Allow header).
        .method_not_allowed_fallback(wrong_method)
        .fallback(|| async {
            Refusal(
                StatusCode::NOT_FOUND,
                "no such page: this server serves only its page and its /api/ routes".into(),
            )
        })
        .with_state(session)
}

/// A route asked with a method it does not answer: 405, as every refusal, a one-line
/// `{"error": ...}` (axum's own 405 has an empty body) that names the methods it
/// answers, as the Allow header axum adds does.
async fn wrong_method(method: axum::http::Method, uri: axum::http::Uri) -> Refusal {
    let path = uri.path();
    let answers = if path == "/api/render" {
        "POST (a run with new settings)"
    } else {
        "GET and HEAD"
    };
    Refusal(
        StatusCode::METHOD_NOT_ALLOWED,
        format!(
            "`{} {}`: this route answers only {answers}",
            method
                .as_str()
                .chars()
                .take(20)
                .collect::<String>()
                .escape_debug(),
            path.chars().take(80).collect::<String>().escape_debug()
        ),
    )
}

/// A parameter parsed as `T`, or its default when absent.
fn param<T: std::str::FromStr>(p: &Params, name: &str, default: Option<T>) -> Result<T, Refusal> {
    match p.get(name) {
        Some(v) => v
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{name}={v}` is not a valid value for {name}"))),
        None => default.ok_or_else(|| bad(format!("the parameter `{name}` is missing"))),
    }
}

fn map_param(p: &Params) -> Result<MapKind, Refusal> {
    match p.get("map").map(|s| s.as_str()).unwrap_or("global") {
        "global" => Ok(MapKind::Global),
        "caustic" => Ok(MapKind::Caustic),
        other => Err(bad(format!(
            "`map={other}`: the map is `global` or `caustic`"
        ))),
    }
}

/// The run a request is about: `run=previous` for the one before, `run=other` for
/// the other program's map run with the current run's settings (`serve --photon-map`),
/// else the current.
fn finished(s: &Session, p: &Params) -> Result<Arc<Finished>, Refusal> {
    let which = p.get("run").map(|s| s.as_str()).unwrap_or("current");
    let f = match which {
        "current" => s.current(),
        "previous" => s.previous(),
        "other" if s.other_map.is_none() => {
            return Err(Refusal(
                StatusCode::NOT_FOUND,
                "there is no other map: start the server with --photon-map FILE".into(),
            ))
        }
        "other" => s.current().and_then(|f| f.other.clone()),
        other => {
            return Err(bad(format!(
                "`run={other}`: the run is `current`, `previous` or `other`"
            )))
        }
    };
    f.ok_or_else(|| match which {
        "previous" => Refusal(StatusCode::NOT_FOUND, "there is no previous run yet".into()),
        _ => Refusal(
            StatusCode::SERVICE_UNAVAILABLE,
            "the first run has not finished yet: ask /api/status".into(),
        ),
    })
}

/// Runs `work` off the server's threads, on the session's pool.
async fn blocking<T: Send + 'static>(
    s: &Arc<Session>,
    work: impl FnOnce(&Session) -> T + Send + 'static,
) -> Result<T, Refusal> {
    let s = s.clone();
    tokio::task::spawn_blocking(move || s.install(|| work(&s)))
        .await
        .map_err(|e| Refusal(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))
}

async fn info(State(s): State<Arc<Session>>) -> Answer {
    Ok(json_text(to_text(&InfoAnswer::of(&s))))
}

async fn status(State(s): State<Arc<Session>>) -> Answer {
    Ok(json_text(to_text(&StatusAnswer::of(&s))))
}

async fn render_png(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(png(finished(&s, &p)?.render_png.clone()))
}

/// The frame's radiance as little-endian f32 triples, row-major from the top-left:
/// what `render` writes to a float image, for the page's cursor readout.
/// `run=image`: the other program's image (`serve --image`), as read.
async fn radiance(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f;
    let frame =
        match (p.get("run").map(String::as_str), &s.image) {
            (Some("image"), Some((_, image))) => image,
            (Some("image"), None) => return Err(Refusal(
                StatusCode::NOT_FOUND,
                "there is no other image: start the server with --photon-map FILE --image IMAGE"
                    .into(),
            )),
            _ => {
                f = finished(&s, &p)?;
                &f.run.frame
            }
        };
    let mut bytes = Vec::with_capacity(frame.pixels.len() * 12);
    for px in &frame.pixels {
        for c in px.to_array() {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    Ok(([(header::CONTENT_TYPE, "application/octet-stream")], bytes).into_response())
}

async fn overlay(s: &Arc<Session>, p: &Params) -> Result<Arc<overlay::Overlay>, Refusal> {
    let f = finished(s, p)?;
    let name = p.get("name").cloned().unwrap_or_default();
    if !VIEW_PICTURES.contains(&name.as_str()) {
        return Err(bad(format!(
            "`name={name}`: the overlays are {}",
            VIEW_PICTURES.join(", ")
        )));
    }
    let depth: u32 = param(p, "depth", Some(6))?;
    if !(1..=MAX_DEPTH).contains(&depth) {
        return Err(bad(format!("`depth={depth}` is not in 1..={MAX_DEPTH}")));
    }
    blocking(s, move |_| overlay::view_overlay(&f, &name, depth))
        .await?
        .map_err(Refusal::from)
}

/// The plot of one of `dump`'s pictures, at the view's size.
async fn overlay_png(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(png(overlay(&s, &p).await?.png.clone()))
}

/// That picture's description (title, legend, colour bar), as manifest.json has it.
async fn overlay_json(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(json_text(overlay(&s, &p).await?.description.clone()))
}

/// The difference layer of the latest and the previous run, drawn once per pair.
async fn difference(s: &Arc<Session>, png: bool) -> Result<Vec<u8>, Refusal> {
    let (a, b) = match (s.current(), s.previous()) {
        (Some(a), Some(b)) => (a, b),
        _ => {
            return Err(Refusal(
                StatusCode::NOT_FOUND,
                "the difference needs two runs: there is no previous run yet".into(),
            ))
        }
    };
    let key = format!("difference {} {png}", b.id);
    let bytes = blocking(s, move |_| {
        a.kept.get_or(key, || {
            super::difference::difference(&a, &b).map(|o| {
                Some(if png {
                    o.png
                } else {
                    o.description.into_bytes()
                })
            })
        })
    })
    .await??;
    Ok(bytes.as_ref().clone().unwrap_or_default())
}

/// `|luminance A − luminance B|` per pixel, at the view's size.
async fn difference_png(State(s): State<Arc<Session>>) -> Answer {
    Ok(png(difference(&s, true).await?))
}

/// Its description (title, colour bar, notes).
async fn difference_json(State(s): State<Arc<Session>>) -> Answer {
    Ok(json_text(
        String::from_utf8_lossy(&difference(&s, false).await?).into_owned(),
    ))
}

fn pixel(p: &Params) -> Result<(u32, u32), Refusal> {
    Ok((param(p, "x", None)?, param(p, "y", None)?))
}

/// `photonscope explain SCENE --pixel X,Y [--sample K] --json` with the run's flags.
async fn explain(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = finished(&s, &p)?;
    let xy = pixel(&p)?;
    let sample: u32 = param(&p, "sample", Some(0))?;
    let text = blocking(&s, move |_| explain_json(&f.context(), xy, sample)).await??;
    Ok(json_text(text))
}

/// `photonscope trace SCENE --photon I --map M --json` with the run's flags.
async fn trace(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = traceable(finished(&s, &p)?)?;
    let id: u32 = param(&p, "photon", None)?;
    let map = map_param(&p)?;
    let text = blocking(&s, move |_| {
        trace_json(&f.context(), map, TraceWhat::Photon(id))
    })
    .await??;
    Ok(json_text(text))
}

/// `photonscope query SCENE --pixel X,Y --map M --json` with the run's flags.
async fn query(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = finished(&s, &p)?;
    let xy = pixel(&p)?;
    let map = map_param(&p)?;
    let order = order_param(&p)?;
    let text = blocking(&s, move |_| {
        query_json(&f.context(), map, QueryAt::Pixel(xy.0, xy.1), order)
    })
    .await??;
    Ok(json_text(text))
}

/// `order=renderer|book` (default: the renderer's).
fn order_param(p: &Params) -> Result<SearchOrder, Refusal> {
    match p.get("order").map(String::as_str) {
        None => Ok(SearchOrder::Renderer),
        Some(o) => SearchOrder::parse(o).ok_or_else(|| {
            let names = SearchOrder::ALL.map(SearchOrder::name);
            bad(format!(
                "`order={o}`: the orders are {}",
                names.join(" and ")
            ))
        }),
    }
}

fn check_pixel(f: &Finished, xy: (u32, u32)) -> Result<(), Refusal> {
    Ok(photonscope_inspect::answers::check_pixel(
        f.run.settings,
        xy,
    )?)
}

async fn gather_marks(s: &Arc<Session>, p: &Params) -> Result<overlay::Marks, Refusal> {
    let f = finished(s, p)?;
    let (x, y) = pixel(p)?;
    check_pixel(&f, (x, y))?;
    let legend = param(p, "legend", Some(1u8))? != 0;
    Ok(blocking(s, move |_| overlay::gather_marks(&f, x, y, legend)).await??)
}

async fn gather_png(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(png(gather_marks(&s, &p).await?.png))
}

/// The gather marks' legend (`{title, legend: [{label, colour}]}`): the words and
/// colours gather.png draws.
async fn gather_json(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(json_text(to_text(
        &gather_marks(&s, &p).await?.legend.to_model(),
    )))
}

/// A run whose photons photonscope traced itself: `run=other` is refused, since
/// another program's photons cannot be traced again.
fn traceable(f: Arc<Finished>) -> Result<Arc<Finished>, Refusal> {
    match &f.run.origin {
        None => Ok(f),
        Some(o) => Err(Refusal(
            StatusCode::NOT_FOUND,
            format!(
                "the photons of {} are another program's: photonscope traces only its own photons",
                o.name
            ),
        )),
    }
}

async fn path_marks(s: &Arc<Session>, p: &Params) -> Result<overlay::Marks, Refusal> {
    let f = traceable(finished(s, p)?)?;
    let id: u32 = param(p, "photon", None)?;
    let map = map_param(p)?;
    photonscope_inspect::answers::check_trace(&f.run.maps, map, TraceWhat::Photon(id))?;
    let legend = param(p, "legend", Some(1u8))? != 0;
    Ok(blocking(s, move |_| overlay::photon_path(&f, map, id, legend)).await??)
}

async fn path_png(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(png(path_marks(&s, &p).await?.png))
}

/// The photon path's legend, as [`gather_json`] gives the gather's.
async fn path_json(State(s): State<Arc<Session>>, p: Params) -> Answer {
    Ok(json_text(to_text(
        &path_marks(&s, &p).await?.legend.to_model(),
    )))
}

/// The photon drawn nearest to image point (x, y) (fractional pixels of the render).
async fn photon_at(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = finished(&s, &p)?;
    let x: f32 = param(&p, "x", None)?;
    let y: f32 = param(&p, "y", None)?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(bad("x and y must be finite numbers"));
    }
    let map = map_param(&p)?;
    let found = blocking(&s, move |_| {
        let k = f.view.scale() as f32;
        // Within 3 render pixels of the click (at least 6 overlay pixels).
        overlay::photon_at(&f, map, x * k, y * k, (3.0 * k).max(6.0))
    })
    .await?;
    match found {
        Some(photon) => Ok(json_text(to_text(&PhotonAt { map, photon }))),
        None => Err(Refusal(
            StatusCode::NOT_FOUND,
            format!("no visible {} photon is drawn near {x},{y}", map.name()),
        )),
    }
}

async fn step_png(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = finished(&s, &p)?;
    let xy = pixel(&p)?;
    let map = map_param(&p)?;
    let order = order_param(&p)?;
    let k: usize = param(&p, "step", Some(0))?;
    let plane = p.get("plane").cloned().unwrap_or_else(|| "xz".into());
    if !["xy", "xz", "yz"].contains(&plane.as_str()) {
        return Err(bad(format!(
            "`plane={plane}`: the planes are xy, xz and yz"
        )));
    }
    let legend = param(&p, "legend", Some(1u8))? != 0;
    let key = format!(
        "step.png {xy:?} {} {} {k} {plane} {legend}",
        map.name(),
        order.name()
    );
    let bytes = blocking(&s, move |_| {
        f.kept.get_or(key, || {
            overlay::search_step(&f, map, xy, k, &plane, order, legend).map(Some)
        })
    })
    .await??;
    Ok(png(bytes.as_ref().clone().unwrap_or_default()))
}

/// explain --out's final-gather.png (`which=gather`, the default) or cache-lookup.png
/// (`which=lookup`) of pixel x,y.
async fn final_gather_png(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = finished(&s, &p)?;
    let xy = pixel(&p)?;
    let lookup = match p.get("which").map(String::as_str) {
        None | Some("gather") => false,
        Some("lookup") => true,
        Some(w) => {
            return Err(bad(format!(
                "`which={w}`: the pictures are gather and lookup"
            )))
        }
    };
    // Drawn over the run's own frame (nothing is rendered again), once per run, pixel
    // and picture.
    let key = format!("final-gather.png {xy:?} {lookup}");
    let bytes = blocking(&s, move |_| {
        f.kept.get_or(key, || {
            let backdrop = photonscope_inspect::backdrop::Backdrop::Frame(&f.run.frame);
            let fig = photonscope_inspect::final_gather_figure::pixel_figure(
                &f.context(),
                xy,
                lookup,
                backdrop,
            )?;
            fig.map(|f| super::png::canvas(&f.canvas)).transpose()
        })
    })
    .await??;
    bytes.as_ref().clone().map(png).ok_or_else(|| {
        Refusal(
            StatusCode::NOT_FOUND,
            format!(
                "pixel {},{} has no {}",
                xy.0,
                xy.1,
                if lookup {
                    "cache lookup that used a record"
                } else {
                    "final gather"
                }
            ),
        )
    })
}

/// The step picture's description: its legend's colours are the picture's.
async fn step_json(State(s): State<Arc<Session>>, p: Params) -> Answer {
    let f = finished(&s, &p)?;
    let xy = pixel(&p)?;
    let map = map_param(&p)?;
    let order = order_param(&p)?;
    let k: usize = param(&p, "step", Some(0))?;
    let key = format!("step.json {xy:?} {} {} {k}", map.name(), order.name());
    let bytes = blocking(&s, move |_| {
        f.kept.get_or(key, || {
            overlay::search_step_description(&f, map, xy, k, order).map(|t| Some(t.into_bytes()))
        })
    })
    .await??;
    let text = String::from_utf8_lossy(bytes.as_ref().as_deref().unwrap_or_default()).into_owned();
    Ok(json_text(text))
}

/// Starts a run with the settings panel's fields (a JSON object of strings), checked as
/// the command line checks them; 422 with each refused field's message otherwise.
async fn rerender(State(s): State<Arc<Session>>, body: Bytes) -> Answer {
    let fields: serde_json::Map<String, Value> = serde_json::from_slice(&body)
        .map_err(|e| bad(format!("the body is not a JSON object of settings: {e}")))?;
    let fields: Vec<(String, String)> = fields
        .into_iter()
        .map(|(k, v)| {
            let v = match v {
                Value::String(s) => s,
                Value::Null => String::new(),
                other => other.to_string(),
            };
            (k, v)
        })
        .collect();
    let base = s
        .current()
        .map_or_else(|| s.base.clone(), |f| f.flags.clone());
    let flags = match form::apply(&base, &fields) {
        Ok(f) => f,
        Err(errors) => {
            let v = RefusedFields {
                errors: errors.into_iter().collect(),
            };
            return Ok((StatusCode::UNPROCESSABLE_ENTITY, json_text(to_text(&v))).into_response());
        }
    };
    let job = s
        .start(flags)
        .map_err(|e| Refusal(StatusCode::UNPROCESSABLE_ENTITY, e.to_string()))?;
    let v = Started { job: job.id };
    Ok((StatusCode::ACCEPTED, json_text(to_text(&v))).into_response())
}

/// An embedded file of the page: its content type and bytes.
pub struct Embedded {
    pub mime: &'static str,
    pub bytes: &'static [u8],
}

impl Embedded {
    fn response(&self) -> Response {
        Response::builder()
            .header(header::CONTENT_TYPE, self.mime)
            .header(header::CACHE_CONTROL, "no-cache")
            .body(Body::from(self.bytes))
            .unwrap_or_else(|_| StatusCode::INTERNAL_SERVER_ERROR.into_response())
    }
}
