//! photonscope's integration tests: one binary, one module per area.

mod browser;
mod cache;
mod check;
mod check_maps;
mod common;
mod debugger;
mod determinism;
mod docs_numbers;
mod docs_pictures;
mod errors;
mod export;
mod faults;
mod figures;
mod fuzz;
mod glass;
mod http;
mod kdtree;
mod legibility;
mod methods;
mod physics;
mod schema;
mod serve;
mod siege;
mod smooth;
mod snapshots;
mod sppm;
