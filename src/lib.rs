//! texrast: a CPU tile-based quad rasterizer with an emulated GPU texture unit.
//!
//! This crate is the command-line tool's library half: it joins the three member
//! crates. [`render`] hands the rasterizer a quad shader that calls the texture unit;
//! [`report`] turns a frame's counters into the stats JSON; [`bench`] times renders.
//!
//! ```text
//! scenes::Scene ──► render::render_scene ──► rasterizer::render ──► quads ──► texunit::sample_quad_with
//! ```

pub mod aa_args;
pub mod bench;
pub mod canvas;
pub mod colormap;
pub mod compare;
pub mod evalcli;
pub mod exit;
pub mod font;
pub mod heatmap;
pub mod info;
pub mod metrics;
pub mod output;
pub mod pfm;
pub mod plot;
pub mod progress;
pub mod reference;
pub mod render;
pub mod report;
pub mod scene_load;
pub mod shade;
pub mod sweep;
pub mod tile_progress;
