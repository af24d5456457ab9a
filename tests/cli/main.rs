//! Integration tests: the `cspace` binary run as a user runs it, on scenes written by code.

mod closed_form;
mod compute;
mod errors;
mod example;
mod fast;
mod fixture;
mod planning;
mod render;
mod scene_input;
