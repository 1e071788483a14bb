//! Tuning studies of added mass: the classical tuned-mass-damper baseline ([`tmd`]), the
//! tuning of the track radius ([`tune`]), damping from free decays ([`decay`]), one case and
//! its metrics ([`case`]), cached parallel sweeps ([`sweep`]), design charts and the HTML
//! index ([`charts`]), and sweeps spread over `gsa worker` processes over zenoh
//! ([`distributed`]).

pub mod case;
#[cfg(feature = "charts")]
pub mod charts;
pub mod decay;
#[cfg(feature = "bridge")]
pub mod distributed;
pub mod sweep;
pub mod tmd;
pub mod tune;
