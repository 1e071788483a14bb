//! The path of the container's centre, parametrised by its arc length s (m).
//!
//! The track surface is offset by the container's outer radius R_o: a circular track of radius
//! R_t gives a centre circle of radius L = R_t - R_o; an incline with a concave blend of radius
//! R_f and a floor gives a line, an arc of radius R_f - R_o and a line. The container's dynamics
//! need only the centre c(s), the unit tangent t(s) and the curvature kappa(s) (dt/ds = kappa n,
//! n the left normal), the rolling loss, where the container starts and, on a pendulum track,
//! the small-amplitude frequency: everything the rest of gsa asks of a track is a method of
//! [`Track`], so a new shape (a measured polynomial ramp) is a new [`Shape`] and its arms here.

use crate::V3;
use crate::config::TrackConfig;
use serde::{Deserialize, Serialize};

/// The track under the rolling container: its centre path and its rolling loss.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// The centre path.
    pub shape: Shape,
    /// Viscous rolling loss c_roll of container on track (N s/m).
    pub rolling_loss: f64,
}

/// Centre path of the rolling container.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Shape {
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
    /// Builds the track from the configuration and the container's outer radius (m).
    pub fn new(cfg: &TrackConfig, r_o: f64) -> Track {
        let (shape, rolling_loss) = match *cfg {
            TrackConfig::Circular {
                radius_m,
                rolling_loss_n_s_m,
            } => (
                Shape::Circular {
                    l: radius_m - r_o,
                    r_o,
                },
                rolling_loss_n_s_m,
            ),
            TrackConfig::Incline {
                angle_deg,
                height_m,
                blend_radius_m,
                rolling_loss_n_s_m,
            } => {
                let theta = angle_deg.to_radians();
                let (st, ct) = theta.sin_cos();
                // Blend circle tangent to the floor at x = 0: centre (0, R_f). The incline
                // touches it where the surface normal is (sin, cos).
                let p1 = [-blend_radius_m * st, blend_radius_m * (1.0 - ct)];
                let s1 = (height_m - p1[1]) / st;
                let incline = Shape::Incline {
                    theta,
                    rb: blend_radius_m - r_o,
                    o: [0.0, blend_radius_m],
                    s1,
                    r_o,
                };
                (incline, rolling_loss_n_s_m)
            }
        };
        Track {
            shape,
            rolling_loss,
        }
    }

    /// Centre-path radius L of a circular track (m); None for other tracks.
    pub fn pendulum_length(&self) -> Option<f64> {
        match self.shape {
            Shape::Circular { l, .. } => Some(l),
            _ => None,
        }
    }

    /// Arc length of the start of the floor (m), for incline tracks.
    pub fn floor_start(&self) -> Option<f64> {
        match self.shape {
            Shape::Incline { theta, rb, s1, .. } => Some(s1 + rb * theta),
            _ => None,
        }
    }

    /// Arc length where the container starts (m): `angle_rad` from the lowest point of a
    /// pendulum track, the top of an incline (s = 0).
    pub fn start(&self, angle_rad: f64) -> f64 {
        self.rest_start(angle_rad, 0.0)
    }

    /// Arc length where the container starts on a floor tilted by `tilt_rad` (m): `angle_rad`
    /// from the point where it rests, the lowest point of the tilted pendulum track
    /// (phi = -tilt, where the tangent turned by the tilt is level); the top of an incline.
    pub fn rest_start(&self, angle_rad: f64, tilt_rad: f64) -> f64 {
        match self.shape {
            Shape::Circular { l, .. } => (angle_rad - tilt_rad) * l,
            Shape::Incline { .. } => 0.0,
        }
    }

    /// Small-amplitude frequency of a container of mass `m_c` and rolling mass `m_eff`
    /// (kg) on a pendulum track, sqrt(m_c g / (m_eff L)) / 2 pi (Hz): below the point
    /// pendulum's, as the container's own rotation takes part. None on other tracks.
    ///
    /// ```
    /// use gsa::absorber::Track;
    /// use gsa::config::TrackConfig;
    /// let t = Track::new(&TrackConfig::Circular { radius_m: 0.7, rolling_loss_n_s_m: 0.0 }, 0.04);
    /// // A thin shell rolls with m_eff = 2 m_c: sqrt(2) below the point pendulum on L = 0.66 m.
    /// let f = t.frequency_hz(0.1, 0.2).unwrap();
    /// let point = (gsa::G / 0.66f64).sqrt() / (2.0 * std::f64::consts::PI);
    /// assert!((f * 2f64.sqrt() - point).abs() < 1e-12);
    /// ```
    pub fn frequency_hz(&self, m_c: f64, m_eff: f64) -> Option<f64> {
        let l = self.pendulum_length()?;
        Some((m_c * crate::G / (m_eff * l)).sqrt() / (2.0 * std::f64::consts::PI))
    }

    /// Centre, tangent and curvature at arc length `s` (m).
    pub fn at(&self, s: f64) -> PathPoint {
        match self.shape {
            Shape::Circular { l, r_o } => {
                let (sp, cp) = (s / l).sin_cos();
                PathPoint {
                    c: V3::new(l * sp, r_o + l - l * cp, 0.0),
                    t: V3::new(cp, sp, 0.0),
                    kappa: 1.0 / l,
                }
            }
            Shape::Incline {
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
