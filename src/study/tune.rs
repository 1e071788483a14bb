//! `gsa tune`: the track radius that tunes the rolling container, charge included, to a target
//! frequency, and the mass ratios that go with it. SI units.
//!
//! Small rolling on a circular track (centre path radius L = R_t - R_o, container spin
//! alpha = -(L / R_o) phi). The settled charge, of mass m_s, its centre of mass a distance d
//! below the axis and polar moment I_s about that centre, behaves between two limits:
//! - rigid (it turns with the container):
//!   omega^2 = g (m_tot + m_s d L / R_o^2) / (L (m_c + I_c/R_o^2 + m_s (1 - d/R_o)^2 + I_s/R_o^2));
//! - sliding (it translates with the centre but does not turn):
//!   omega^2 = g m_tot / (L (m_c + I_c / R_o^2 + m_s)).
//!
//! Both are solved for L. The real charge lies between; `measure` and `tune_measured` find it
//! by simulation. A rigid charge, offset below the axis, also rocks the container on its own:
//! in that limit no track radius gets below sqrt(g m_s d / (R_o^2 B)) / 2 pi.

use crate::absorber::{Absorber, Input};
use crate::config::{AbsorberConfig, TrackConfig};
use crate::error::{ConfigError, Result};
use crate::{G, V3};

/// The settled charge as a rigid body, about the container axis at the lowest point.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Charge {
    /// Mass in the whole container (kg).
    pub mass_kg: f64,
    /// Distance of its centre of mass below the container axis (m).
    pub depth_m: f64,
    /// Polar moment about its centre of mass, axis along the container (kg m^2).
    pub polar_moment_kg_m2: f64,
}

/// Track radii for a target frequency.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Tuned {
    /// Target frequency of the container (Hz).
    pub frequency_hz: f64,
    /// Track radius with the charge sliding, not turning (m): the smallest that can tune.
    pub radius_sliding_m: f64,
    /// Track radius with the charge turning with the container (m); None when the target is
    /// below `rocking_floor_hz`.
    pub radius_rigid_m: Option<f64>,
    /// A rigid charge rocks the container even on a flat floor: the lowest frequency of the
    /// rigid limit (Hz).
    pub rocking_floor_hz: f64,
    /// Track radius of the empty container (m).
    pub radius_empty_m: f64,
    /// The charge.
    pub charge: Charge,
    /// Container plus charge (kg).
    pub total_mass_kg: f64,
    /// Effective rolling mass m_c + I_c / R_o^2 + m_s (sliding limit) (kg).
    pub effective_mass_kg: f64,
}

/// The two limits' coefficients: (m_tot, B_rigid, rigid stiffening g m_s d / R_o^2, B_sliding,
/// R_o), SI units.
fn coefficients(cfg: &AbsorberConfig, ch: &Charge) -> (f64, f64, f64, f64, f64) {
    let c = &cfg.container;
    let ro = c.outer_radius_m;
    let i_c = c.polar_moment() / (ro * ro);
    let (m_s, d, i_s) = (ch.mass_kg, ch.depth_m, ch.polar_moment_kg_m2 / (ro * ro));
    let b_rigid = c.mass_kg + i_c + m_s * (1.0 - d / ro).powi(2) + i_s;
    (
        c.mass_kg + m_s,
        b_rigid,
        G * m_s * d / (ro * ro),
        c.mass_kg + i_c + m_s,
        ro,
    )
}

/// Frequencies (Hz) of the sliding and the rigid limit on a track of radius `radius` (m).
pub fn limits(cfg: &AbsorberConfig, ch: &Charge, radius: f64) -> (f64, f64) {
    let (m_tot, b_r, k_r, b_s, ro) = coefficients(cfg, ch);
    let l = radius - ro;
    let tau = 2.0 * std::f64::consts::PI;
    (
        (G * m_tot / (l * b_s)).sqrt() / tau,
        ((G * m_tot / l + k_r) / b_r).sqrt() / tau,
    )
}

/// Places and settles the charge of `cfg` and measures it.
pub fn charge(cfg: &AbsorberConfig) -> Result<Charge> {
    let mut c = cfg.clone();
    c.initial.angle_rad = 0.0;
    let a = Absorber::new(&c)?;
    let centre = a.track().at(a.state().s).c;
    let g = &a.state().dem.grains;
    let scale = a.charge_mass() / g.mass.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let m: f64 = g.mass.iter().sum();
    if m == 0.0 {
        return Ok(Charge::default());
    }
    let cm = g
        .pos
        .iter()
        .zip(&g.mass)
        .fold(V3::zeros(), |s, (p, w)| s + p * *w)
        / m;
    let mut i = 0.0;
    for ((p, w), j) in g.pos.iter().zip(&g.mass).zip(&g.inertia) {
        let d = p - cm;
        i += w * (d.x * d.x + d.y * d.y) + j;
    }
    Ok(Charge {
        mass_kg: m * scale,
        depth_m: centre.y - cm.y,
        polar_moment_kg_m2: i * scale,
    })
}

/// Track radii that tune the container of `cfg` (its track radius is ignored) to `f_hz`.
pub fn tune(cfg: &AbsorberConfig, f_hz: f64) -> Result<Tuned> {
    if !(f_hz.is_finite() && f_hz > 0.0 && f_hz < 100.0) {
        return Err(ConfigError::new("frequency_hz", f_hz, "must be in (0, 100) Hz").into());
    }
    let ch = charge(cfg)?;
    let (m_tot, b_r, k_r, b_s, ro) = coefficients(cfg, &ch);
    let c = &cfg.container;
    let i_c = c.polar_moment() / (ro * ro);
    let w2 = (2.0 * std::f64::consts::PI * f_hz).powi(2);
    let rigid = w2 * b_r - k_r;
    Ok(Tuned {
        frequency_hz: f_hz,
        radius_sliding_m: G * m_tot / (w2 * b_s) + ro,
        radius_rigid_m: (rigid > 0.0).then(|| G * m_tot / rigid + ro),
        rocking_floor_hz: (k_r / b_r).sqrt() / (2.0 * std::f64::consts::PI),
        radius_empty_m: G * c.mass_kg / (w2 * (c.mass_kg + i_c)) + ro,
        charge: ch,
        total_mass_kg: m_tot,
        effective_mass_kg: b_s,
    })
}

/// The track radius whose measured container frequency is `f_hz` (secant iterations from the
/// sliding limit, each a simulated free roll of `cycles` periods): (radius m, measured Hz).
pub fn tune_measured(cfg: &AbsorberConfig, f_hz: f64, cycles: usize) -> Result<(f64, f64)> {
    let t = tune(cfg, f_hz)?;
    let at = |r: f64| -> Result<f64> {
        let mut c = cfg.clone();
        c.track = TrackConfig::Circular {
            radius_m: r,
            rolling_loss_n_s_m: 0.0,
        };
        measure(&c, 0.02, cycles)
    };
    let (mut r0, mut f0) = (t.radius_sliding_m, at(t.radius_sliding_m)?);
    // f^2 ~ 1 / L near the sliding limit: the first guess.
    let ro = cfg.container.outer_radius_m;
    let mut r1 = ro + (r0 - ro) * (f0 / f_hz).powi(2);
    let mut f1 = at(r1)?;
    for _ in 0..4 {
        if (f1 - f_hz).abs() < 1e-3 * f_hz || f1 == f0 {
            break;
        }
        let r2 = r1 + (f_hz - f1) * (r1 - r0) / (f1 - f0);
        if !(r2.is_finite() && r2 > ro) {
            return Err(ConfigError::new(
                "frequency_hz",
                f_hz,
                format!(
                    "not reached: the charge rocks the container at {:.3} Hz or more",
                    t.rocking_floor_hz
                ),
            )
            .into());
        }
        (r0, f0) = (r1, f1);
        r1 = r2;
        f1 = at(r1)?;
    }
    Ok((r1, f1))
}

/// Frequency (Hz) of the container of `cfg` rolling freely from `angle` (rad) on its track,
/// from the mean spacing of the first `cycles` + 1 maxima of its angle (the charge may shift
/// the equilibrium, so zero crossings are not used).
pub fn measure(cfg: &AbsorberConfig, angle: f64, cycles: usize) -> Result<f64> {
    if !matches!(cfg.track, TrackConfig::Circular { .. }) {
        return Err(
            ConfigError::new("track.kind", "incline", "tuning needs the circular track").into(),
        );
    }
    let mut c = cfg.clone();
    c.initial.angle_rad = angle;
    let mut a = Absorber::new(&c)?;
    let l = a.track().pendulum_length().unwrap_or(1.0);
    let h = 1e-3;
    // The charge only raises the frequency above the empty container's: a bound on the time.
    let f_min = crate::absorber::container_frequency(&c).unwrap_or(0.05);
    let t_max = (cycles as f64 + 2.0) / f_min;
    let mut phi = [a.state().s / l; 3];
    let (mut t, mut maxima) = (0.0, Vec::new());
    while maxima.len() <= cycles && t < t_max {
        a.step(h, &Input::default())?;
        t += h;
        phi = [phi[1], phi[2], a.state().s / l];
        if phi[1] > phi[0] && phi[1] >= phi[2] {
            // Parabola through the three points for the time of the maximum.
            let den = phi[0] - 2.0 * phi[1] + phi[2];
            let dt = if den != 0.0 {
                0.5 * h * (phi[0] - phi[2]) / den
            } else {
                0.0
            };
            maxima.push(t - h + dt);
        }
    }
    if maxima.len() < 2 {
        return Err(ConfigError::new("tune", angle, "the container did not oscillate").into());
    }
    let n = maxima.len() - 1;
    Ok(n as f64 / (maxima[n] - maxima[0]))
}
