//! Tuning studies of added mass. So far: the classical tuned-mass-damper baseline ([`tmd`])
//! the tuning of the track radius ([`tune`]), damping from free decays ([`decay`]) and the
//! first part of `gsa study`, cached parallel free-decay sweeps ([`sweep`]).
//! The sweep engine, metrics, charts and distributed runs of the study issue are not built yet.

pub mod decay;
pub mod sweep;
pub mod tmd;
pub mod tune;
