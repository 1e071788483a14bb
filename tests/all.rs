//! The one integration-test binary, laid out like src/.
mod absorber;
mod bridge;
mod cli;
mod common;
mod config;
mod dem;
mod fmi;
mod jobs;
mod layers;
mod structure;
mod shaped_charge;
mod superquadric;
mod tilt;
mod study;
mod view;
