//! The path of the container's centre, parametrised by its arc length s (m).
//!
//! The track surface is offset by the container's outer radius R_o: a circular track of radius
//! R_t gives a centre circle of radius L = R_t - R_o; an incline with a concave blend of radius
//! R_f and a floor gives a line, an arc of radius R_f - R_o and a line. The container's dynamics
//! need only the centre c(s), the unit tangent t(s) and the curvature kappa(s) (dt/ds = kappa n,
//! n the left normal).

use crate::V3;
use crate::config::TrackConfig;
use serde::{Deserialize, Serialize};

/// Centre path of the rolling container.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Track {
    /// Circle of radius `l` (m) about (0, l + r_o): the lowest centre position is (0, r_o).
    Circular {
        /// Centre-path radius L = R_t - R_o (m).
        l: f64,
        /// Outer radius of the container (m).
        r_o: f64,
    },
    /// Incline descending at `theta` (rad), blend arc, floor; s = 0 at the start.
    Incline {
        /// Angle (rad).
        theta: f64,
        /// Centre-path radius of the blend, R_f - R_o (m).
        rb: f64,
        /// Centre of the blend arc (m).
        o: [f64; 2],
        /// Length of the straight incline part of the centre path (m).
        s1: f64,
        /// Outer radius of the container (m).
        r_o: f64,
    },
}

/// Centre position, unit tangent and curvature at one s.
#[derive(Clone, Copy, Debug)]
pub struct PathPoint {
    /// Centre position (m), z = 0.
    pub c: V3,
    /// Unit tangent, direction of increasing s.
    pub t: V3,
    /// Curvature (1/m): dt/ds = kappa * (left normal).
    pub kappa: f64,
}

impl Track {
    /// Builds the centre path from the configuration and the container's outer radius (m).
    pub fn new(cfg: &TrackConfig, r_o: f64) -> Track {
        match *cfg {
            TrackConfig::Circular { radius_m, .. } => Track::Circular {
                l: radius_m - r_o,
                r_o,
            },
            TrackConfig::Incline {
                angle_deg,
                height_m,
                blend_radius_m,
                ..
            } => {
                let theta = angle_deg.to_radians();
                let (st, ct) = theta.sin_cos();
                // Blend circle tangent to the floor at x = 0: centre (0, R_f). The incline
                // touches it where the surface normal is (sin, cos).
                let p1 = [-blend_radius_m * st, blend_radius_m * (1.0 - ct)];
                let s1 = (height_m - p1[1]) / st;
                Track::Incline {
                    theta,
                    rb: blend_radius_m - r_o,
                    o: [0.0, blend_radius_m],
                    s1,
                    r_o,
                }
            }
        }
    }

    /// Centre-path radius L of a circular track (m); None for other tracks.
    pub fn pendulum_length(&self) -> Option<f64> {
        match self {
            Track::Circular { l, .. } => Some(*l),
            _ => None,
        }
    }

    /// Arc length of the start of the floor (m), for incline tracks.
    pub fn floor_start(&self) -> Option<f64> {
        match self {
            Track::Incline { theta, rb, s1, .. } => Some(s1 + rb * theta),
            _ => None,
        }
    }

    /// Centre, tangent and curvature at arc length `s` (m).
    pub fn at(&self, s: f64) -> PathPoint {
        match *self {
            Track::Circular { l, r_o } => {
                let (sp, cp) = (s / l).sin_cos();
                PathPoint {
                    c: V3::new(l * sp, r_o + l - l * cp, 0.0),
                    t: V3::new(cp, sp, 0.0),
                    kappa: 1.0 / l,
                }
            }
            Track::Incline {
                theta,
                rb,
                o,
                s1,
                r_o,
            } => {
                let (st, ct) = theta.sin_cos();
                if s <= s1 {
                    // Point where the incline meets the blend, offset by R_o along its normal.
                    let p = [-o[1] * st + r_o * st, o[1] * (1.0 - ct) + r_o * ct];
                    let back = s1 - s;
                    PathPoint {
                        c: V3::new(p[0] - back * ct, p[1] + back * st, 0.0),
                        t: V3::new(ct, -st, 0.0),
                        kappa: 0.0,
                    }
                } else if s <= s1 + rb * theta {
                    let a = theta - (s - s1) / rb;
                    let (sa, ca) = a.sin_cos();
                    PathPoint {
                        c: V3::new(o[0] - rb * sa, o[1] - rb * ca, 0.0),
                        t: V3::new(ca, -sa, 0.0),
                        kappa: 1.0 / rb,
                    }
                } else {
                    let x = s - (s1 + rb * theta);
                    PathPoint {
                        c: V3::new(x, r_o, 0.0),
                        t: V3::x(),
                        kappa: 0.0,
                    }
                }
            }
        }
    }
}
