//! photonscope: a photon-mapping renderer that shows its work.
//!
//! The pipeline is a chain of plain values, each a pure function of the one before:
//!
//! ```text
//! scene file ─load─▶ Scene ─trace─▶ PhotonPass ─balance─▶ PhotonMap ─gather─▶ Frame
//! ```
//!
//! [`load_scene`] reads a scene, [`build_maps`] runs the photon passes and balances the
//! kd-trees, [`render_frame`] runs the eye pass (as the method's registry entry says), and [`write_image`] writes the result.
//! The debugger commands read the same values and call the same functions with a
//! [`Recorder`] attached.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is how this code says "not positive, or NaN"; the lint would hide the NaN case.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod budget;
pub mod camera;
pub mod check;
pub mod cli;
pub mod commands;
pub mod error;
pub mod export;
pub mod figure;
pub mod geometry;
pub mod inspect;
pub mod interrupt;
pub mod light;
pub mod material;
pub mod method;
pub mod output;
pub mod photon;
pub mod pool;
pub mod progress;
pub mod record;
pub mod render;
pub mod rng;
pub mod sampling;
pub mod scene;
pub mod schema;
pub mod serve;
pub mod settings;
pub mod timings;

pub use error::{Error, Result};
pub use method::{render_frame, render_pixel};
pub use output::write_image;
pub use photon::{build_maps, BuildOptions, MapKind, PhotonMap, PhotonMaps};
pub use progress::{Progress, Silent};
pub use record::{EventLog, NoRecord, Recorder};
pub use render::{Context, Frame};
pub use scene::{load_scene, parse_scene, Scene};
pub use settings::{Estimator, Filter, Method, Settings};
