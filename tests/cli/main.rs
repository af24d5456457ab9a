//! Integration tests: the `cspace` binary run as a user runs it, on scenes written by code.

mod bad_input;
mod closed_form;
mod compute;
mod coordinate;
mod errors;
mod example;
mod fast;
mod fixture;
mod guide;
mod interrupt;
mod perturbed;
mod planning;
mod render;
mod ros;
mod scene_input;
mod store;
mod view;
