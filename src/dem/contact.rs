//! Contact laws: the one boundary between contact geometry/kinematics and force models.
//!
//! The solver finds contacts, measures overlap and relative motion, and hands them to a
//! [`ContactLaw`]; the law returns forces split by kind (normal, tangential, rolling) and the
//! elastic energy it stores. A Hertz-Mindlin law plugs in here without
//! touching neighbour search or integration; a shape model plugs in at the narrow phase
//! ([`super::narrow`]), which computes the geometry every stage hands to the law. All
//! quantities SI.

use super::lanes::{F4, Fx, LANES, Lane, P3};
use crate::V3;
use serde::{Deserialize, Serialize};

/// Geometry and kinematics of one contact, seen from grain `i`.
#[derive(Clone, Copy, Debug, Default)]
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

/// Contacts a column wide, how many the law takes at once: a few dozen keep the columns
/// (about 10 kB) in the first-level cache; a multiple of [`LANES`].
pub const COLUMN: usize = 32;

/// Up to [`COLUMN`] contacts side by side, one array per component (structure of arrays), for
/// a law that runs several at a time ([`ContactLaw::force_columns`]): their inputs and
/// histories in, their forces and histories out. Units as in [`ContactInput`],
/// [`ContactHistory`] and [`ContactForce`].
#[derive(Clone, Debug)]
pub struct ContactColumns {
    /// Contacts held (the first `len` of each column).
    len: usize,
    /// Time step (s), the same for all.
    dt: f64,
    overlap: [f64; COLUMN],
    normal: [[f64; COLUMN]; 3],
    v_rel: [[f64; COLUMN]; 3],
    w_rel: [[f64; COLUMN]; 3],
    m_eff: [f64; COLUMN],
    r_eff: [f64; COLUMN],
    i_roll: [f64; COLUMN],
    xi: [[f64; COLUMN]; 3],
    theta: [[f64; COLUMN]; 3],
    f_n: [f64; COLUMN],
    f_n_damp: [f64; COLUMN],
    f_t: [[f64; COLUMN]; 3],
    f_t_damp: [[f64; COLUMN]; 3],
    m_r: [[f64; COLUMN]; 3],
    m_r_damp: [[f64; COLUMN]; 3],
    spring: [[f64; COLUMN]; 3],
    loss: [[f64; COLUMN]; 2],
}

#[inline(always)]
fn put(col: &mut [[f64; COLUMN]; 3], k: usize, v: V3) {
    (col[0][k], col[1][k], col[2][k]) = (v.x, v.y, v.z);
}

#[inline(always)]
fn get(col: &[[f64; COLUMN]; 3], k: usize) -> V3 {
    V3::new(col[0][k], col[1][k], col[2][k])
}

impl ContactColumns {
    /// Empty columns for steps of `dt` (s).
    pub fn new(dt: f64) -> Self {
        let (z, z3) = ([0.0; COLUMN], [[0.0; COLUMN]; 3]);
        ContactColumns {
            len: 0,
            dt,
            overlap: z,
            normal: z3,
            v_rel: z3,
            w_rel: z3,
            m_eff: z,
            r_eff: z,
            i_roll: z,
            xi: z3,
            theta: z3,
            f_n: z,
            f_n_damp: z,
            f_t: z3,
            f_t_damp: z3,
            m_r: z3,
            m_r_damp: z3,
            spring: z3,
            loss: [z; 2],
        }
    }

    /// Contacts held.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no contact is held.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// True when no further contact fits.
    #[inline(always)]
    pub fn is_full(&self) -> bool {
        self.len == COLUMN
    }

    /// Drops the held contacts (after their forces have been read).
    #[inline(always)]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Adds a contact (its `dt` is the columns'); the columns must not be full
    /// ([`Self::is_full`]).
    #[inline(always)]
    pub fn push(&mut self, c: &ContactInput, h: &ContactHistory) {
        let k = self.len;
        self.overlap[k] = c.overlap;
        put(&mut self.normal, k, c.normal);
        put(&mut self.v_rel, k, c.v_rel);
        put(&mut self.w_rel, k, c.w_rel);
        (self.m_eff[k], self.r_eff[k], self.i_roll[k]) = (c.m_eff, c.r_eff, c.i_roll);
        put(&mut self.xi, k, h.xi);
        put(&mut self.theta, k, h.theta);
        self.len += 1;
    }

    /// Contact `k`'s input.
    #[inline(always)]
    pub fn input(&self, k: usize) -> ContactInput {
        ContactInput {
            overlap: self.overlap[k],
            normal: get(&self.normal, k),
            v_rel: get(&self.v_rel, k),
            w_rel: get(&self.w_rel, k),
            m_eff: self.m_eff[k],
            r_eff: self.r_eff[k],
            i_roll: self.i_roll[k],
            dt: self.dt,
        }
    }

    /// Contact `k`'s history (before the law: the last step's; after: this step's).
    #[inline(always)]
    pub fn history(&self, k: usize) -> ContactHistory {
        ContactHistory {
            xi: get(&self.xi, k),
            theta: get(&self.theta, k),
        }
    }

    /// Contact `k`'s unit normal.
    #[inline(always)]
    pub fn normal(&self, k: usize) -> V3 {
        get(&self.normal, k)
    }

    /// Contact `k`'s forces, after the law.
    #[inline(always)]
    pub fn force(&self, k: usize) -> ContactForce {
        ContactForce {
            f_n: self.f_n[k],
            f_t: get(&self.f_t, k),
            m_r: get(&self.m_r, k),
            m_r_damp: get(&self.m_r_damp, k),
            spring: Springs {
                normal: self.spring[0][k],
                tangential: self.spring[1][k],
                rolling: self.spring[2][k],
            },
            f_n_damp: self.f_n_damp[k],
            f_t_damp: get(&self.f_t_damp, k),
            loss: Losses {
                sliding: self.loss[0][k],
                rolling: self.loss[1][k],
            },
        }
    }

    /// Sets contact `k`'s forces and history.
    #[inline(always)]
    pub fn set(&mut self, k: usize, f: &ContactForce, h: &ContactHistory) {
        self.f_n[k] = f.f_n;
        self.f_n_damp[k] = f.f_n_damp;
        put(&mut self.f_t, k, f.f_t);
        put(&mut self.f_t_damp, k, f.f_t_damp);
        put(&mut self.m_r, k, f.m_r);
        put(&mut self.m_r_damp, k, f.m_r_damp);
        let s = &f.spring;
        (self.spring[0][k], self.spring[1][k], self.spring[2][k]) = (s.normal, s.tangential, s.rolling);
        (self.loss[0][k], self.loss[1][k]) = (f.loss.sliding, f.loss.rolling);
        put(&mut self.xi, k, h.xi);
        put(&mut self.theta, k, h.theta);
    }

    /// Pads the held contacts with copies of the first up to a whole number of [`LANES`], so
    /// that a law in lanes reads no stale entry; `len` is kept. Returns the padded count.
    #[inline(always)]
    fn pad(&mut self) -> usize {
        let (whole, len) = (self.len.next_multiple_of(LANES), self.len);
        let (c, h) = (self.input(0), self.history(0));
        while self.len < whole {
            self.push(&c, &h);
        }
        self.len = len;
        whole
    }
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
    /// Forces for the contacts held in `c` (its first `c.len`), the same as [`Self::force`]
    /// on each, bit for bit; their histories updated in the columns. The pair stage packs its
    /// contacts into columns for this; a law without a form in lanes keeps this default, one
    /// call of [`Self::force`] a contact.
    #[inline(always)]
    fn force_columns(&self, c: &mut ContactColumns) {
        for k in 0..c.len() {
            let mut h = c.history(k);
            let f = self.force(&c.input(k), &mut h);
            c.set(k, &f, &h);
        }
    }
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
fn into_plane<R: Lane>(v: P3<R>, n: P3<R>) -> P3<R> {
    let v_n = v.dot(n);
    let old2 = v.norm_squared();
    let w = v - n.scale(v_n);
    let new2 = w.norm_squared();
    // sqrt(old2 / new2) = (1 - eps)^(-1/2), eps = v_n^2 / old2: tiny, as the normal turns
    // little in one step; the series is exact to rounding there.
    let eps = v_n * v_n / old2;
    let series = R::splat(1.0) + eps * (R::splat(0.5) + R::splat(0.375) * eps);
    let small = eps.lt(R::splat(1e-4));
    let turned = R::ne(v_n, R::splat(0.0));
    // Where no lane is turned further, the series holds for all that use it.
    let s = if R::any(R::and(turned, R::not(small))) {
        R::select(small, series, (old2 / new2).sqrt())
    } else {
        series
    };
    // Already in the plane: as it is; in it with no length left: the projection.
    P3::select(turned, P3::select(new2.gt(R::splat(0.0)), w.scale(s), w), v)
}

/// `a + lambda b` with lambda in (0, 1) such that |a + lambda b| = cap, for a spring `a` under
/// the cap whose dashpot `b` takes it over: only the part of the dashpot acts that brings the
/// force to the cap.
#[inline(always)]
fn dashpot_to_cap<R: Lane>(a: P3<R>, b: P3<R>, cap: R) -> R {
    let (a2, ab, b2) = (a.norm_squared(), a.dot(b), b.norm_squared());
    (-ab + (ab * ab + b2 * (cap * cap - a2)).max(R::splat(0.0)).sqrt()) / b2
}

/// [`ContactInput`] in lanes.
#[derive(Clone, Copy)]
struct LawIn<R> {
    overlap: R,
    normal: P3<R>,
    v_rel: P3<R>,
    w_rel: P3<R>,
    m_eff: R,
    r_eff: R,
    i_roll: R,
    dt: R,
}

/// [`ContactForce`] in lanes.
struct LawOut<R> {
    f_n: R,
    f_t: P3<R>,
    m_r: P3<R>,
    m_r_damp: P3<R>,
    springs: [R; 3],
    f_n_damp: R,
    f_t_damp: P3<R>,
    sliding: R,
    rolling: R,
}

impl LinearSpringDashpot {
    /// The law, written once for one contact or for several in lanes (see [`super::lanes`]);
    /// `xi` and `theta` are the contact's history, updated in place.
    #[inline(always)]
    fn law<R: Lane>(&self, c: &LawIn<R>, xi_h: &mut P3<R>, theta_h: &mut P3<R>) -> LawOut<R> {
        let k = R::splat;
        let zero = P3::splat(k(0.0));
        let n = c.normal;
        let vn = c.v_rel.dot(n);
        let sqrt_m = c.m_eff.sqrt();
        let c_n = k(self.damp_n) * sqrt_m;
        // Repulsive only: a dashpot may not pull the grains together.
        let f_n = (k(self.k_n) * c.overlap - c_n * vn).max(k(0.0));

        // Tangential spring: carry the history into the current tangent plane (keeping its
        // length, so rotation of the contact stores or releases no energy), then add this step.
        let v_t = c.v_rel - n.scale(vn);
        let old = into_plane(*xi_h, n);
        let xi = old + v_t.scale(c.dt);
        let cap = k(self.mu) * f_n;
        let spring2 = k(self.k_t) * k(self.k_t) * xi.norm_squared();
        let sliding = spring2.gt(cap * cap);
        // Sliding: the spring truncated to the Coulomb limit, the dashpot idle. The friction
        // force mu F_n does work on the slip, the part of the relative displacement the spring
        // did not take up.
        let (xi_cap, slip_t) = if R::any(sliding) {
            let xi_cap = xi.scale(cap / spring2.sqrt());
            (xi_cap, k(0.5) * k(self.k_t) * (xi - xi_cap).dot(old + xi_cap))
        } else {
            (xi, k(0.0))
        };
        // Sticking: spring and dashpot. Over the cap only by its dashpot, just the part of
        // the dashpot acts that brings the force to the cap, with the spring as it is: so the
        // dissipative part stays a dashpot force (negative work for any motion) and the spring
        // stores exactly the work done on it.
        let spring = (-xi).scale(k(self.k_t));
        let dash = (-v_t).scale(k(self.damp_t) * sqrt_m);
        let f = spring + dash;
        let over = f.norm_squared().gt(cap * cap);
        let f_stick = if R::any(R::and(over, R::not(sliding))) {
            P3::select(over, spring + dash.scale(dashpot_to_cap(spring, dash, cap)), f)
        } else {
            f
        };
        let xi = P3::select(sliding, xi_cap, xi);
        let f_t = P3::select(sliding, (-xi_cap).scale(k(self.k_t)), f_stick);
        *xi_h = xi;
        let f_t_damp = f_t + xi.scale(k(self.k_t));

        // Rolling resistance (Ai et al. 2011, model C): spring on the relative rolling rotation
        // and a dashpot C_r = 2 eta_r sqrt(I_r k_r), capped at mu_r R_eff F_n; at the cap the
        // spring is truncated and the dashpot idle, as for sliding.
        let (mut m_r, mut m_r_damp, mut e_r, mut slip_r) = (zero, zero, k(0.0), k(0.0));
        if self.mu_r > 0.0 {
            let k_r = k(2.25) * k(self.k_n) * k(self.mu_r) * k(self.mu_r) * c.r_eff * c.r_eff;
            let w_roll = c.w_rel - n.scale(c.w_rel.dot(n));
            // Carried into the tangent plane with its length kept, as the tangential spring.
            let th_old = into_plane(*theta_h, n);
            let th = th_old + w_roll.scale(c.dt);
            let cap_r = k(self.mu_r) * c.r_eff * f_n;
            let m2 = k_r * k_r * th.norm_squared();
            let rolling = m2.gt(cap_r * cap_r);
            let (th_cap, slip) = if R::any(rolling) {
                let th_cap = th.scale(cap_r / m2.sqrt());
                (th_cap, k(0.5) * k_r * (th - th_cap).dot(th_old + th_cap))
            } else {
                (th, k(0.0))
            };
            let spring = (-th).scale(k_r);
            let (m_stick, damp_stick) = if self.eta_r > 0.0 {
                let dash = (-w_roll).scale(k(2.0) * k(self.eta_r) * (c.i_roll * k_r).sqrt());
                // Over the cap only by its dashpot: just enough of the dashpot acts to bring
                // the torque to the cap (as for the tangential force).
                let over = (spring + dash).norm_squared().gt(cap_r * cap_r);
                let lambda = if R::any(R::and(over, R::not(rolling))) {
                    R::select(over, dashpot_to_cap(spring, dash, cap_r), k(1.0))
                } else {
                    k(1.0)
                };
                let d = dash.scale(lambda);
                (spring + d, d)
            } else {
                (spring, zero)
            };
            m_r = P3::select(rolling, (-th_cap).scale(k_r), m_stick);
            m_r_damp = P3::select(rolling, zero, damp_stick);
            slip_r = R::select(rolling, slip, k(0.0));
            let th = P3::select(rolling, th_cap, th);
            e_r = k(0.5) * k_r * th.norm_squared();
            *theta_h = th;
        }
        LawOut {
            f_n,
            f_t,
            m_r,
            m_r_damp,
            springs: [
                k(0.5) * k(self.k_n) * c.overlap * c.overlap,
                k(0.5) * k(self.k_t) * xi.norm_squared(),
                e_r,
            ],
            f_n_damp: f_n - k(self.k_n) * c.overlap,
            f_t_damp,
            sliding: R::select(sliding, slip_t, k(0.0)),
            rolling: slip_r,
        }
    }
}

impl ContactLaw for LinearSpringDashpot {
    #[inline(always)]
    fn force(&self, c: &ContactInput, h: &mut ContactHistory) -> ContactForce {
        let input = LawIn {
            overlap: c.overlap,
            normal: c.normal.into(),
            v_rel: c.v_rel.into(),
            w_rel: c.w_rel.into(),
            m_eff: c.m_eff,
            r_eff: c.r_eff,
            i_roll: c.i_roll,
            dt: c.dt,
        };
        let (mut xi, mut theta) = (P3::from(h.xi), P3::from(h.theta));
        let o = self.law(&input, &mut xi, &mut theta);
        (h.xi, h.theta) = (xi.into(), theta.into());
        ContactForce {
            f_n: o.f_n,
            f_t: o.f_t.into(),
            m_r: o.m_r.into(),
            m_r_damp: o.m_r_damp.into(),
            spring: Springs {
                normal: o.springs[0],
                tangential: o.springs[1],
                rolling: o.springs[2],
            },
            f_n_damp: o.f_n_damp,
            f_t_damp: o.f_t_damp.into(),
            loss: Losses {
                sliding: o.sliding,
                rolling: o.rolling,
            },
        }
    }

    #[inline(always)]
    fn force_columns(&self, c: &mut ContactColumns) {
        let whole = c.pad();
        let ld = |a: &[f64; COLUMN], q: usize| Fx(a[q..q + LANES].try_into().unwrap());
        let ld3 = |a: &[[f64; COLUMN]; 3], q: usize| P3 {
            x: ld(&a[0], q),
            y: ld(&a[1], q),
            z: ld(&a[2], q),
        };
        let st = |a: &mut [f64; COLUMN], q: usize, v: F4| a[q..q + LANES].copy_from_slice(&v.0);
        let st3 = |a: &mut [[f64; COLUMN]; 3], q: usize, v: P3<F4>| {
            st(&mut a[0], q, v.x);
            st(&mut a[1], q, v.y);
            st(&mut a[2], q, v.z);
        };
        for q in (0..whole).step_by(LANES) {
            let input = LawIn {
                overlap: ld(&c.overlap, q),
                normal: ld3(&c.normal, q),
                v_rel: ld3(&c.v_rel, q),
                w_rel: ld3(&c.w_rel, q),
                m_eff: ld(&c.m_eff, q),
                r_eff: ld(&c.r_eff, q),
                i_roll: ld(&c.i_roll, q),
                dt: F4::splat(c.dt),
            };
            let (mut xi, mut theta) = (ld3(&c.xi, q), ld3(&c.theta, q));
            let o = self.law(&input, &mut xi, &mut theta);
            st3(&mut c.xi, q, xi);
            st3(&mut c.theta, q, theta);
            st(&mut c.f_n, q, o.f_n);
            st(&mut c.f_n_damp, q, o.f_n_damp);
            st3(&mut c.f_t, q, o.f_t);
            st3(&mut c.f_t_damp, q, o.f_t_damp);
            st3(&mut c.m_r, q, o.m_r);
            st3(&mut c.m_r_damp, q, o.m_r_damp);
            for (col, v) in c.spring.iter_mut().zip(o.springs) {
                st(col, q, v);
            }
            st(&mut c.loss[0], q, o.sliding);
            st(&mut c.loss[1], q, o.rolling);
        }
    }

    fn contact_time(&self, c: &Collision) -> f64 {
        // t_c = pi / sqrt(k/m - (C_n / 2m)^2) with C_n = 2 beta sqrt(m k).
        std::f64::consts::PI / (self.k_n / c.m_eff * (1.0 - self.beta * self.beta)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contacts that take every branch of the law: fresh and old histories, histories off the
    /// tangent plane (a little and a lot), sticking, sliding, a dashpot over the cap, rolling
    /// at and under its cap.
    fn every_kind(n: usize) -> Vec<(ContactInput, ContactHistory)> {
        let mut seed = 7u64;
        let mut u = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|k| {
                let v = |s: f64, u: &mut dyn FnMut() -> f64| V3::new(u() - 0.5, u() - 0.5, u() - 0.5) * s;
                let normal = v(1.0, &mut u).normalize();
                let (xi, theta) = match k % 5 {
                    0 => (V3::zeros(), V3::zeros()),
                    1 => (v(1e-9, &mut u), v(1e-4, &mut u)),
                    2 => (v(3e-6, &mut u), v(1e-2, &mut u)),
                    _ => {
                        let (a, b) = (v(4e-8, &mut u), v(3e-5, &mut u));
                        (a - normal * (a.dot(&normal) * (1.0 - 1e-3)), b - normal * b.dot(&normal))
                    }
                };
                let c = ContactInput {
                    overlap: 1e-8 + 5e-7 * u(),
                    normal,
                    v_rel: v(if k % 7 == 0 { 2.0 } else { 2e-3 }, &mut u),
                    w_rel: v(if k % 3 == 0 { 50.0 } else { 2.0 }, &mut u),
                    m_eff: 5e-7 + 5e-7 * u(),
                    r_eff: 2e-4 + 2e-4 * u(),
                    i_roll: 3e-14,
                    dt: 5e-6,
                };
                (c, ContactHistory { xi, theta })
            })
            .collect()
    }

    #[test]
    fn the_law_in_columns_gives_what_it_gives_one_contact_at_a_time_bit_for_bit() {
        let law = LinearSpringDashpot::new(600.0, 171.0, 0.75, 0.7, 0.1).with_rolling_damping(0.3);
        let all = every_kind(4 * COLUMN + 13);
        let bits = |f: &ContactForce, h: &ContactHistory| {
            let v = [f.f_t, f.m_r, f.m_r_damp, f.f_t_damp, h.xi, h.theta];
            let (e, l) = (&f.spring, &f.loss);
            let s = [f.f_n, f.f_n_damp, e.normal, e.tangential, e.rolling, l.sliding, l.rolling];
            v.iter().flat_map(|v| [v.x, v.y, v.z]).chain(s).map(f64::to_bits).collect::<Vec<_>>()
        };
        let (mut sliding, mut rolling) = (0, 0);
        // A short last column too (13 contacts: padded to 16 inside).
        for chunk in all.chunks(COLUMN) {
            let mut cols = ContactColumns::new(5e-6);
            for (c, h) in chunk {
                cols.push(c, h);
            }
            law.force_columns(&mut cols);
            assert_eq!(cols.len(), chunk.len());
            for (k, (c, h)) in chunk.iter().enumerate() {
                let mut h1 = *h;
                let f1 = law.force(c, &mut h1);
                assert_eq!(bits(&cols.force(k), &cols.history(k)), bits(&f1, &h1), "contact {k}");
                sliding += (f1.loss.sliding > 0.0) as usize;
                rolling += (f1.loss.rolling > 0.0) as usize;
            }
        }
        // Both caps were reached by some and not by others.
        assert!(sliding > 10 && sliding < all.len() - 10, "{sliding} of {} slide", all.len());
        assert!(rolling > 10 && rolling < all.len() - 10, "{rolling} of {} roll", all.len());
    }
}
