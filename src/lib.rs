//! # gsa: granular sloshing absorber simulator
//!
//! A cylinder partly filled with sand rolls on a curved track fixed to a swaying structure;
//! the grains' collisions and shear dissipate the sway. gsa models the grains one by one (DEM),
//! two-way coupled with the rolling container and with the structure.
//!
//! Layers, each depending only on those above it in this list:
//! - [`config`]: the serde configurations; every absorber setting defined once in
//!   [`config::settings`] (key, default, range, unit), which the layers below read;
//! - [`dem`]: grains, contact laws, the narrow phase ([`dem::narrow`]), neighbour search,
//!   walls, time stepping, behind the [`dem::Backend`] trait the absorber drives;
//! - [`absorber`]: container, track, frames, reaction force, energy books, snapshots;
//! - [`structure`]: SDOF and shear building, exact linear stepping;
//! - [`coupling`]: the in-process co-simulation loop (the exchange an FMU offers);
//! - [`analysis`]: peaks, log decrement, frequencies (the one damping figure);
//! - [`ground_motion`]: records, sines, sweeps and white noise at the base;
//! - [`variables`]: the variable tables of the co-simulation models (GranularAbsorber,
//!   ShearBuilding), built from the settings, which feed the modelDescription, the FMU and
//!   the bridge;
//! - [`cosim`]: co-simulation slaves over those tables, the API the FMU and bridge drive;
//! - [`fmi2`]: the FMI 2.0 C types, declared once for the FMU crate and the host;
//! - [`model_description`] (feature `xml`): modelDescription.xml written from a table, and read;
//! - [`host`] (feature `host`): an FMI 2.0 Co-Simulation importer, packaging, `gsa cosim`;
//! - [`bridge`] (feature `bridge`): the zenoh lockstep service and its Rust client;
//! - [`jobs`]: the CLI's scenarios (drum, decay, roll-down, run, bench) as library calls,
//!   one file each;
//! - [`study`]: TMD baselines, the tuning of the track radius, sweeps of cases (over
//!   [`jobs`]), charts, distributed sweeps;
//! - [`charts`] (feature `charts`): PNG and SVG line charts and heat maps with a bundled font.
//!
//! The step pipeline of one communication step, [`absorber::Absorber::step`]:
//! for each DEM sub-step: half drift container and grains -> neighbour list if needed ->
//! pair forces -> gather, wall forces, kick, half drift -> container kick -> books.
//!
//! SI units everywhere (m, kg, s, N, J, rad).
//!
//! # Example
//!
//! The README's API snippet (a test keeps the two the same):
//!
//! ```
//! use gsa::absorber::{Absorber, Input};
//!
//! fn main() -> Result<(), gsa::error::Error> {
//!     let mut cfg = gsa::config::AbsorberConfig::default(); // the lab prototype, 1 % fill
//!     cfg.charge.slice_length_m = Some(0.02); // a 20 mm periodic slice: 618 grains
//!     let mut a = Absorber::new(&cfg)?; // places and settles the charge
//!     let out = a.step(1e-3, &Input { a_x: 0.5, ..Input::default() })?; // one communication step
//!     println!("F_x = {} N", out.f_x_n); // step-averaged by impulse
//!     let snap = a.snapshot(); // whole state, bitwise restorable
//!     a.step(1e-3, &Input::default())?;
//!     a.restore(&snap)?;
//!     assert_eq!(a.snapshot().state_bytes(), snap.state_bytes());
//!     Ok(())
//! }
//! ```

pub mod absorber;
pub mod analysis;
#[cfg(feature = "charts")]
pub mod charts;
#[cfg(feature = "bridge")]
pub mod bridge;
pub mod config;
pub mod cosim;
pub mod coupling;
pub mod dem;
pub mod error;
pub mod fmi2;
pub mod ground_motion;
#[cfg(feature = "host")]
pub mod host;
pub mod jobs;
#[cfg(feature = "xml")]
pub mod model_description;
pub mod rng;
pub mod structure;
pub mod study;
pub mod variables;

/// Three-vector of f64 (SI units of whatever it holds).
pub type V3 = nalgebra::Vector3<f64>;

/// Standard gravity (m/s^2).
pub const G: f64 = 9.80665;
