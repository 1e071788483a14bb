//! Contact laws: the one boundary between contact geometry/kinematics and force models.
//!
//! The solver finds contacts, measures overlap and relative motion, and hands them to a
//! [`ContactLaw`]; the law returns forces split by kind (normal, tangential, rolling) and the
//! elastic energy it stores. A Hertz-Mindlin law plugs in here without
//! touching neighbour search or integration; a shape model plugs in at the narrow phase
//! ([`super::narrow`]), which computes the geometry every stage hands to the law. All
//! quantities SI.

use crate::V3;
use serde::{Deserialize, Serialize};

/// Geometry and kinematics of one contact, seen from grain `i`.
#[derive(Clone, Copy, Debug)]
pub struct ContactInput {
    /// Overlap delta (m), positive in contact.
    pub overlap: f64,
    /// Unit normal pointing from the partner towards grain `i`.
    pub normal: V3,
    /// Velocity of `i`'s contact point minus the partner's (m/s).
    pub v_rel: V3,
    /// Angular velocity of `i` minus the partner's (rad/s).
    pub w_rel: V3,
    /// Effective mass m_i m_j / (m_i + m_j) (kg); m_i against a wall.
    pub m_eff: f64,
    /// Effective radius R_i R_j / (R_i + R_j) (m); R_i against a wall.
    pub r_eff: f64,
    /// Effective rolling inertia about the contact point (kg m^2), for the rolling dashpot.
    pub i_roll: f64,
    /// Time step (s).
    pub dt: f64,
}

/// History a contact carries from step to step (one per contact, owned by the solver).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactHistory {
    /// Accumulated tangential spring displacement xi (m).
    pub xi: V3,
    /// Accumulated rolling spring rotation (rad).
    pub theta: V3,
}

/// Forces on grain `i` from one contact (the partner gets the opposite force).
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactForce {
    /// Normal force magnitude (N), >= 0.
    pub f_n: f64,
    /// Tangential force at the contact point (N).
    pub f_t: V3,
    /// Rolling-resistance torque (N m), spring and dashpot.
    pub m_r: V3,
    /// Dissipative part of `m_r`: the rolling dashpot (zero at the cap and without damping).
    pub m_r_damp: V3,
    /// Elastic energy stored in the normal, tangential and rolling springs (J).
    pub spring: Springs,
    /// Dissipative part of the normal force, f_n - k_n delta (N): the dashpot, or what the
    /// clamp at zero removed of the spring.
    pub f_n_damp: f64,
    /// Dissipative part of the tangential force, f_t + k_t xi (N): the dashpot (zero while
    /// sliding).
    pub f_t_damp: V3,
    /// Energy dissipated by the tangential and rolling caps this step (J): the capped force,
    /// averaged over the step as the springs' own energy bookkeeping does,
    /// (k/2)(trial - capped) . (old + capped), times the slip (trial - capped).
    pub loss: Losses,
}

/// Elastic energy of a contact's springs, or a sum of them (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Springs {
    /// Normal spring (J).
    pub normal: f64,
    /// Tangential spring (J).
    pub tangential: f64,
    /// Rolling spring (J).
    pub rolling: f64,
}

impl Springs {
    /// Adds `o`, part by part.
    #[inline(always)]
    pub fn add(&mut self, o: &Springs) {
        self.normal += o.normal;
        self.tangential += o.tangential;
        self.rolling += o.rolling;
    }
    /// `self` times `k`.
    pub fn scaled(&self, k: f64) -> Springs {
        Springs {
            normal: self.normal * k,
            tangential: self.tangential * k,
            rolling: self.rolling * k,
        }
    }
    /// All three (J).
    pub fn total(&self) -> f64 {
        self.normal + self.tangential + self.rolling
    }
}

/// Energy the caps took from the springs: Coulomb sliding and rolling (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Losses {
    /// Sliding at the Coulomb cap (J).
    pub sliding: f64,
    /// Rolling at the rolling-resistance cap (J).
    pub rolling: f64,
}

impl Losses {
    /// Adds `o`, part by part.
    #[inline(always)]
    pub fn add(&mut self, o: &Losses) {
        self.sliding += o.sliding;
        self.rolling += o.rolling;
    }
}

/// A binary collision, as the time-step estimate sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// Effective mass (kg).
    pub m_eff: f64,
    /// Effective radius (m).
    pub r_eff: f64,
    /// Normal impact speed (m/s).
    pub v_impact: f64,
}

impl Collision {
    /// Impact speed assumed for the step estimate (m/s): the charge of an absorber moves at
    /// well under this; a law whose contact time falls with speed is then on the safe side.
    pub const IMPACT_SPEED: f64 = 1.0;

    /// The collision of effective mass `m_eff` and radius `r_eff` at [`Self::IMPACT_SPEED`].
    pub fn lightest(m_eff: f64, r_eff: f64) -> Self {
        Collision {
            m_eff,
            r_eff,
            v_impact: Self::IMPACT_SPEED,
        }
    }
}

/// A contact force model.
pub trait ContactLaw: Send + Sync + Clone {
    /// Forces for one contact; updates the contact's history in place.
    fn force(&self, c: &ContactInput, h: &mut ContactHistory) -> ContactForce;
    /// Duration of the binary collision `c` (s): the time step is a fraction of the shortest.
    /// The linear law's depends on the effective mass alone; a Hertz law's also on the radius
    /// and the impact speed.
    fn contact_time(&self, c: &Collision) -> f64;
}

/// Linear spring-dashpot normal law, tangential spring with history and Coulomb cap, and an
/// elastic-plastic spring-dashpot rolling resistance (Ai et al. 2011), as in docs/model.md section 6.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearSpringDashpot {
    /// Normal stiffness k_n (N/m).
    pub k_n: f64,
    /// Tangential stiffness k_t (N/m).
    pub k_t: f64,
    /// Damping ratio beta = C_n / (2 sqrt(m_eff k_n)), from the restitution (see `new`).
    pub beta: f64,
    /// Coulomb friction coefficient mu (-).
    pub mu: f64,
    /// Rolling friction coefficient mu_r (-): torque cap mu_r R_eff F_n.
    pub mu_r: f64,
    /// Viscous damping ratio eta_r of the rolling resistance (-): the rolling dashpot
    /// 2 eta_r sqrt(I_r k_r), I_r the pair's rolling inertia about the contact. 0: none.
    #[serde(default)]
    pub eta_r: f64,
    /// 2 beta sqrt(k_n) and 2 beta sqrt(k_t), kept so that a contact takes one square root.
    damp_n: f64,
    damp_t: f64,
}

impl LinearSpringDashpot {
    /// Builds the law from stiffnesses (N/m), restitution e in (0, 1], and friction coefficients.
    ///
    /// The damping ratio is chosen so that a binary collision under this law, with its force
    /// clamped at zero, rebounds with exactly `restitution`. The textbook
    /// beta = -ln e / sqrt(pi^2 + ln^2 e) holds only without the clamp: with it the grains part
    /// when the force vanishes, before the overlap does, and rebound faster (e = 0.6 would come
    /// out as 0.63).
    ///
    /// Panics on a restitution outside [[`min_restitution`], 1]; configurations are checked
    /// before a law is built (`material.restitution`), and [`Self::try_new`] returns the error.
    pub fn new(k_n: f64, k_t: f64, restitution: f64, mu: f64, mu_r: f64) -> Self {
        Self::try_new(k_n, k_t, restitution, mu, mu_r).unwrap_or_else(|e| panic!("{e}"))
    }

    /// As [`Self::new`], with an error for a restitution the law cannot meet.
    pub fn try_new(k_n: f64, k_t: f64, e: f64, mu: f64, mu_r: f64) -> Result<Self, String> {
        let beta = beta_for_restitution(e)?;
        let (damp_n, damp_t) = (2.0 * beta * k_n.sqrt(), 2.0 * beta * k_t.sqrt());
        Ok(Self {
            k_n,
            k_t,
            beta,
            mu,
            mu_r,
            eta_r: 0.0,
            damp_n,
            damp_t,
        })
    }

    /// This law with the rolling dashpot's damping ratio `eta_r` (-, >= 0).
    pub fn with_rolling_damping(mut self, eta_r: f64) -> Self {
        self.eta_r = eta_r;
        self
    }
}

/// Restitution of a binary collision under the clamped linear spring-dashpot with damping
/// ratio `beta` < 1 (Schwager and Poeschel 2007): the contact ends when the force
/// k delta + C delta_dot first vanishes, before the overlap does.
pub fn clamped_restitution(beta: f64) -> f64 {
    // Unit natural frequency: delta = e^{-beta t} sin(w t) / w, w = sqrt(1 - beta^2).
    let w = (1.0 - beta * beta).sqrt();
    let te = (std::f64::consts::PI - (2.0 * beta * w).atan2(w * w - beta * beta)) / w;
    let (s, c) = (w * te).sin_cos();
    -(-beta * te).exp() * (c - beta / w * s)
}

/// The lowest restitution the law meets: e at beta = 1/sqrt 2, about 0.208. A stronger
/// dashpot (beta up to infinity gives e down to 0) would need time steps well below t_c / 20
/// for the explicit dashpot to stay stable, so gsa refuses lower restitutions instead of
/// meeting them with an unstable step.
pub fn min_restitution() -> f64 {
    clamped_restitution(std::f64::consts::FRAC_1_SQRT_2)
}

/// Damping ratio whose clamped collision rebounds with restitution `e` in
/// [[`min_restitution`], 1]; an error naming the range otherwise (never a silent clamp).
pub fn beta_for_restitution(e: f64) -> Result<f64, String> {
    let e_min = min_restitution();
    if !(e >= e_min && e <= 1.0) {
        return Err(format!(
            "restitution {e} is outside [{e_min:.4}, 1]: below {e_min:.4} the dashpot needs a \
             smaller time step than gsa's t_c / 20"
        ));
    }
    if e == 1.0 {
        return Ok(0.0);
    }
    // e(beta) falls monotonically from 1 at beta = 0 (and on past 1/sqrt 2, see above).
    let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_1_SQRT_2);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if clamped_restitution(mid) > e {
            lo = mid
        } else {
            hi = mid
        }
    }
    Ok(0.5 * (lo + hi))
}

/// A spring displacement `v` carried into the tangent plane of the current normal `n`, its
/// length kept (the contact's rotation stores or releases no energy).
#[inline(always)]
fn into_plane(mut v: V3, n: V3) -> V3 {
    let v_n = v.dot(&n);
    if v_n != 0.0 {
        let old2 = v.norm_squared();
        v -= n * v_n;
        let new2 = v.norm_squared();
        if new2 > 0.0 {
            // sqrt(old2 / new2) = (1 - eps)^(-1/2), eps = v_n^2 / old2: tiny, as the normal
            // turns little in one step; the series is exact to rounding there.
            let eps = v_n * v_n / old2;
            v *= if eps < 1e-4 {
                1.0 + eps * (0.5 + 0.375 * eps)
            } else {
                (old2 / new2).sqrt()
            };
        }
    }
    v
}

impl ContactLaw for LinearSpringDashpot {
    #[inline(always)]
    fn force(&self, c: &ContactInput, h: &mut ContactHistory) -> ContactForce {
        let n = c.normal;
        let vn = c.v_rel.dot(&n);
        let sqrt_m = c.m_eff.sqrt();
        let c_n = self.damp_n * sqrt_m;
        // Repulsive only: a dashpot may not pull the grains together.
        let f_n = (self.k_n * c.overlap - c_n * vn).max(0.0);

        // Tangential spring: carry the history into the current tangent plane (keeping its
        // length, so rotation of the contact stores or releases no energy), then add this step.
        let v_t = c.v_rel - n * vn;
        let mut xi = into_plane(h.xi, n);
        let old = xi;
        xi += v_t * c.dt;
        let cap = self.mu * f_n;
        let xi2 = xi.norm_squared();
        let spring2 = self.k_t * self.k_t * xi2;
        let mut slip_t = 0.0;
        let f_t = if spring2 > cap * cap {
            // Sliding: truncate the spring to the Coulomb limit; the dashpot is idle. The
            // friction force mu F_n does work on the slip, the part of the relative
            // displacement the spring did not take up.
            let trial = xi;
            xi *= cap / spring2.sqrt();
            slip_t = 0.5 * self.k_t * (trial - xi).dot(&(old + xi));
            -xi * self.k_t
        } else {
            let c_t = self.damp_t * sqrt_m;
            let spring = -xi * self.k_t;
            let dash = -v_t * c_t;
            let f = spring + dash;
            let f2 = f.norm_squared();
            if f2 > cap * cap {
                // The spring is under the cap and the dashpot takes the force over it: only
                // the part lambda of the dashpot acts that brings the force to the cap, with
                // the spring as it is. So the dissipative part stays a dashpot force (it does
                // negative work for any motion) and the spring stores exactly the work done on
                // it; scaling spring and dashpot together would book part of the spring's
                // energy as dissipated. lambda in (0, 1) solves |spring + lambda dash| = cap.
                let (a2, ab, b2) = (spring.norm_squared(), spring.dot(&dash), dash.norm_squared());
                let lambda = (-ab + (ab * ab + b2 * (cap * cap - a2)).max(0.0).sqrt()) / b2;
                spring + dash * lambda
            } else {
                f
            }
        };
        h.xi = xi;
        let f_t_damp = f_t + xi * self.k_t;

        // Rolling resistance (Ai et al. 2011, model C): spring on the relative rolling rotation
        // and a dashpot C_r = 2 eta_r sqrt(I_r k_r), capped at mu_r R_eff F_n; at the cap the
        // spring is truncated and the dashpot idle, as for sliding.
        let mut m_r = V3::zeros();
        let mut m_r_damp = V3::zeros();
        let mut e_r = 0.0;
        let mut slip_r = 0.0;
        if self.mu_r > 0.0 {
            let k_r = 2.25 * self.k_n * self.mu_r * self.mu_r * c.r_eff * c.r_eff;
            let w_roll = c.w_rel - n * c.w_rel.dot(&n);
            // Carried into the tangent plane with its length kept, as the tangential spring:
            // a contact that turns stores or releases no rolling energy.
            let mut th = into_plane(h.theta, n);
            let th_old = th;
            th += w_roll * c.dt;
            let cap_r = self.mu_r * c.r_eff * f_n;
            let m2 = k_r * k_r * th.norm_squared();
            if m2 > cap_r * cap_r {
                let trial = th;
                th *= cap_r / m2.sqrt();
                slip_r = 0.5 * k_r * (trial - th).dot(&(th_old + th));
                m_r = -th * k_r;
            } else {
                let spring = -th * k_r;
                m_r = spring;
                if self.eta_r > 0.0 {
                    let dash = -w_roll * (2.0 * self.eta_r * (c.i_roll * k_r).sqrt());
                    let m = spring + dash;
                    // Over the cap only by its dashpot: just enough of the dashpot acts to
                    // bring the torque to the cap (as for the tangential force).
                    let lambda = if m.norm_squared() > cap_r * cap_r {
                        let (a2, ab, b2) =
                            (spring.norm_squared(), spring.dot(&dash), dash.norm_squared());
                        (-ab + (ab * ab + b2 * (cap_r * cap_r - a2)).max(0.0).sqrt()) / b2
                    } else {
                        1.0
                    };
                    m_r_damp = dash * lambda;
                    m_r = spring + m_r_damp;
                }
            }
            e_r = 0.5 * k_r * th.norm_squared();
            h.theta = th;
        }
        ContactForce {
            f_n,
            f_t,
            m_r,
            m_r_damp,
            spring: Springs {
                normal: 0.5 * self.k_n * c.overlap * c.overlap,
                tangential: 0.5 * self.k_t * xi.norm_squared(),
                rolling: e_r,
            },
            f_n_damp: f_n - self.k_n * c.overlap,
            f_t_damp,
            loss: Losses {
                sliding: slip_t,
                rolling: slip_r,
            },
        }
    }

    fn contact_time(&self, c: &Collision) -> f64 {
        // t_c = pi / sqrt(k/m - (C_n / 2m)^2) with C_n = 2 beta sqrt(m k).
        std::f64::consts::PI / (self.k_n / c.m_eff * (1.0 - self.beta * self.beta)).sqrt()
    }
}
