//! Tuning studies of added mass. So far: the classical tuned-mass-damper baseline ([`tmd`])
//! the tuning of the track radius ([`tune`]) and damping from free decays ([`decay`]).
//! The sweep engine, metrics, charts and distributed runs of the study issue are not built yet.

pub mod decay;
pub mod tmd;
pub mod tune;
