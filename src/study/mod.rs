//! Tuning studies of added mass. So far: the classical tuned-mass-damper baseline ([`tmd`])
//! and the tuning of the track radius ([`tune`]).
//! The sweep engine, metrics, charts and distributed runs of the study issue are not built yet.

pub mod tmd;
pub mod tune;
