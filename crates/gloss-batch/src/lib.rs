//! Batch rendering with Gloss (docs/batch.md): a job file names inputs
//! (scene and model files, or globs), a camera set and a sweep of scene
//! keys; [`Plan::new`] expands it into frames, [`local::run`] renders the
//! pending ones on every core into an output folder ([`Output`]) whose
//! manifest makes a re-run resume where a killed one stopped. The Python
//! package drives the same steps on a Ray cluster (`gloss.batch`), with the
//! inputs' files shipped once per input ([`render::Recorder`]) and the
//! results written by the driver through the same [`Output`].
//!
//! The data's way: [`job`] (the file, checked) → [`plan`] (frames, output
//! names from [`pattern`], cameras from [`views`]) → [`manifest::pending`]
//! (what a re-run still needs) → [`render`] (load, place the camera, render,
//! encode) → [`manifest::Output`] (files renamed into place, a record
//! appended).

#![deny(missing_docs)]
// No unsafe code here: every unsafe block of the project is in the library
// and listed in docs/robustness.md ("Guarantees").
#![forbid(unsafe_code)]

pub mod job;
pub mod local;
pub mod manifest;
pub mod pattern;
pub mod plan;
pub mod remote;
pub mod render;
pub mod views;

pub use job::Job;
pub use manifest::{Output, Record};
pub use plan::{Frame, Plan};
