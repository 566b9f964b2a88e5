//! photonscope's core: everything from a scene file to a rendered frame.
//!
//! ```text
//! scene file ─load─▶ Scene ─trace─▶ PhotonPass ─balance─▶ PhotonMap ─gather─▶ Frame
//! ```
//!
//! This crate is the pipeline and nothing above it: it knows nothing of the debugger's
//! models, of figures or of the browser page (the inspect crate and the application
//! read what it records). Its modules, from the ground up:
//!
//! ```text
//! error, interrupt, input, progress, timings, rng, sampling, persist
//!                                                       the run's vocabulary, input files
//! geometry/, camera, material, light                    what rays meet
//! settings/, scene/                                     the settings' values, the scene
//! record/                                               the Recorder the passes report to
//! photon/                                               photon passes, the kd-tree, estimates
//! budget                                                the memory budget
//! render/                                               the eye pass and its parts
//! method/                                               the render methods and their registry
//! settings_table/                                       the one table of settings
//! load/                                                 reading scene and OBJ files
//! estimate, output                                      memory estimates, image files
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is how this code says "not positive, or NaN"; the lint would hide the NaN case.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod budget;
pub mod camera;
pub mod error;
pub mod estimate;
pub mod geometry;
pub mod input;
pub mod interrupt;
pub mod light;
pub mod load;
pub mod material;
pub mod method;
pub mod output;
pub mod persist;
pub mod photon;
pub mod progress;
pub mod record;
pub mod render;
pub mod rng;
pub mod sampling;
pub mod scene;
pub mod settings;
pub mod settings_table;
pub mod timings;

pub use error::{Error, Result};
