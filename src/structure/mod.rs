//! Linear structures that carry the absorber: an SDOF oscillator, an n-storey shear building,
//! a cantilever of beam elements whose tip sways and tilts ([`beam`]), and a general linear
//! model from its matrices; driven by ground acceleration and by the absorber's force (and,
//! where the absorber floor tilts, its moment).
//!
//! Equations (displacements x of the degrees of freedom relative to the ground, m or rad):
//!   M x'' + C x' + K x = -M r a_g(t) + e_f F(t) + s e_t M_z(t)
//! with r the ground influence vector (1 on sways), e_f the sway that carries the absorber,
//! e_t its floor's rotation (s = +1 for a rotation about +z, -1 for a beam slope dw/dy),
//! stepped exactly (matrix exponential of the state-space system) for a ground acceleration
//! linear over the step and an absorber force and moment constant over the step, which is
//! exactly the step-averaged load the absorber returns. No period error, no numerical damping.
//! The absolute acceleration of a sway is (M^-1 (-C x' - K x + loads)) there.
//!
//! A cantilever's tip also drops as the strip bends (it keeps its length): y = -x^T G x / 2
//! with G the quadratic form of the slope (integral of w'^2 dy), so its vertical acceleration
//! is y'' = -(x'^T G x' + x^T G x''), x'' relative to the ground. The structure stays linear:
//! the drop is kinematics handed to the absorber (its a_y); the dynamic part of the vertical
//! load it would return is of second order and left out (the static weight is in the
//! geometric stiffness). SI units.

pub mod beam;

use crate::config::{DampingConfig, StructureConfig};
use crate::error::SimResult;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// State of a structure (restorable).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StructureState {
    /// Time (s).
    pub time_s: f64,
    /// Displacements of the degrees of freedom relative to the ground (m, or rad for
    /// rotations); floors for a building.
    pub x: Vec<f64>,
    /// Their velocities (m/s, rad/s).
    pub v: Vec<f64>,
}

/// A linear tuned mass damper attached to the absorber floor (see `Structure::with_tmd`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AttachedTmd {
    /// Mass moving with the floor (kg).
    pub rigid_mass_kg: f64,
    /// The damper's moving mass (kg).
    pub mass_kg: f64,
    /// Spring to the floor (N/m).
    pub stiffness_n_m: f64,
    /// Dashpot to the floor (N s/m).
    pub damping_n_s_m: f64,
}

/// The motion of the absorber floor, as the absorber takes it (docs/model.md section 2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mount {
    /// Absolute horizontal acceleration (m/s^2).
    pub a_x: f64,
    /// Absolute vertical acceleration (m/s^2): a cantilever tip's, from its drop as the strip
    /// bends; zero for floors that only sway.
    pub a_y: f64,
    /// Tilt about +z (rad), its rate (rad/s) and angular acceleration (rad/s^2); zero for a
    /// floor that stays level or when the tilt is not exchanged.
    pub theta: f64,
    /// d theta / dt (rad/s).
    pub theta_dot: f64,
    /// d^2 theta / dt^2 (rad/s^2).
    pub theta_ddot: f64,
}

/// The exact discrete-time system for one step size: z' = phi z + g0 u0 + g1 (u1 - u0).
#[derive(Clone, Debug)]
struct Discrete {
    dt: f64,
    phi: DMatrix<f64>,
    g0: DMatrix<f64>,
    g1: DMatrix<f64>,
}

/// A linear structure with exact stepping.
#[derive(Clone, Debug)]
pub struct Structure {
    m: DMatrix<f64>,
    /// The mass matrix without an added inertia ([`Structure::set_added_inertia`]).
    m_own: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    m_inv: DMatrix<f64>,
    floor: usize,
    /// The absorber floor's rotation: its degree of freedom and the sign s with theta = s x.
    tilt: Option<(usize, f64)>,
    /// Ground influence vector r.
    influence: DVector<f64>,
    /// The slope's quadratic form G whose x^T G x / 2 is the absorber floor's drop (m), for a
    /// cantilever whose tip's rise is handed on; None where the floor only sways.
    rise: Option<DMatrix<f64>>,
    /// Mode shapes are signed so that this degree of freedom moves positively.
    sign_dof: usize,
    st: StructureState,
    cache: Option<Discrete>,
}

/// How the damping matrix is had: from a rule, or given.
enum Damping {
    Rule(DampingConfig),
    Matrix(DMatrix<f64>),
}

/// What a model contributes: its matrices and where the absorber sits on it.
struct Parts {
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    damping: Damping,
    /// The absorber's sway.
    floor: usize,
    /// The absorber floor's rotation and its sign (theta = s x).
    tilt: Option<(usize, f64)>,
    influence: DVector<f64>,
    /// Mode shapes are signed so this degree of freedom moves positively.
    sign_dof: usize,
    /// The slope's quadratic form of a cantilever whose tip's rise is handed on.
    rise: Option<DMatrix<f64>>,
}

fn rows(a: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(a.len(), a.len(), |i, j| a[i][j])
}

impl Structure {
    /// Builds the matrices from a validated configuration.
    pub fn new(cfg: &StructureConfig) -> SimResult<Self> {
        Self::carrying(cfg, 0.0)
    }

    /// As [`Structure::new`], with `carried_kg` (kg) added at the absorber's sway: the part of
    /// an absorber that moves with its floor (a tuned mass damper's dead mass).
    pub fn carrying(cfg: &StructureConfig, carried_kg: f64) -> SimResult<Self> {
        cfg.validate()?;
        let Parts {
            mut m,
            k,
            damping,
            floor,
            tilt,
            influence,
            sign_dof,
            rise,
        } = parts(cfg)?;
        m[(floor, floor)] += carried_kg;
        let n = m.nrows();
        let bad = |f: &str, why: &str| -> crate::error::SimError {
            crate::error::ConfigError::new(f, "given", why.to_string()).into()
        };
        // `inverse` checks positive definiteness (positive diagonal, or a Cholesky factor).
        let m_inv = inverse(&m).ok_or_else(|| bad("structure.mass", "must be positive definite"))?;
        let (omega, phi) = modes(&m, &k, sign_dof);
        if omega.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(bad(
                "structure.stiffness",
                "must be positive definite: every mode needs a positive frequency",
            ));
        }
        let c = damping_matrix(damping, &m, &k, &omega, &phi)?;
        Ok(Structure {
            m_own: m.clone(),
            m,
            c,
            k,
            m_inv,
            floor,
            tilt,
            influence,
            rise,
            sign_dof,
            st: StructureState {
                time_s: 0.0,
                x: vec![0.0; n],
                v: vec![0.0; n],
            },
            cache: None,
        })
    }

    /// Number of floors (degrees of freedom).
    pub fn floors(&self) -> usize {
        self.m.nrows()
    }
    /// Index (0-based) of the floor carrying the absorber.
    pub fn absorber_floor(&self) -> usize {
        self.floor
    }
    /// Total mass that moves with the ground, r^T M r (kg): the floor masses of a building;
    /// strip plus tip mass for a cantilever.
    pub fn total_mass(&self) -> f64 {
        if self.tilt.is_none() && self.influence.iter().all(|&r| r == 1.0) && is_diagonal(&self.m) {
            return self.m.diagonal().sum();
        }
        (self.influence.transpose() * &self.m * &self.influence)[(0, 0)]
    }
    /// Mass matrix (kg).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.m
    }
    /// Stiffness matrix (N/m).
    pub fn stiffness_matrix(&self) -> &DMatrix<f64> {
        &self.k
    }
    /// Damping matrix (N s/m).
    pub fn damping_matrix(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Undamped natural frequencies, ascending (Hz).
    pub fn frequencies_hz(&self) -> Vec<f64> {
        modes(&self.m, &self.k, self.sign_dof)
            .0
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
    /// Mass-normalised mode shapes as columns.
    pub fn mode_shapes(&self) -> DMatrix<f64> {
        modes(&self.m, &self.k, self.sign_dof).1
    }
    /// Current state.
    pub fn state(&self) -> &StructureState {
        &self.st
    }
    /// Replaces the state (restore).
    pub fn set_state(&mut self, s: StructureState) {
        self.st = s;
    }
    /// Displacement of the absorber floor (m).
    pub fn floor_displacement(&self) -> f64 {
        self.st.x[self.floor]
    }
    /// True when the absorber floor tilts and its rotation is exchanged with the absorber.
    pub fn tilts(&self) -> bool {
        self.tilt.is_some()
    }
    /// Tilt of the absorber floor about +z (rad); 0 when it does not tilt.
    pub fn floor_tilt(&self) -> f64 {
        self.tilt.map_or(0.0, |(d, s)| s * self.st.x[d])
    }

    /// Vertical displacement of the absorber floor (m, up positive): a cantilever tip's drop
    /// -x^T G x / 2 as the strip bends; 0 for floors that only sway.
    pub fn floor_rise(&self) -> f64 {
        self.rise.as_ref().map_or(0.0, |g| {
            let x = DVector::from_column_slice(&self.st.x);
            -0.5 * x.dot(&(g * &x))
        })
    }

    /// The absorber floor's motion under the absorber's force `f` (N) and moment `m_z` (N m)
    /// with the ground accelerating at `a_g` (m/s^2): absolute horizontal and vertical
    /// acceleration, tilt and its rates.
    pub fn mount(&self, f: f64, m_z: f64, a_g: f64) -> Mount {
        let acc = self.loaded_accelerations(f, m_z);
        let mut out = Mount {
            a_x: acc[self.floor],
            ..Mount::default()
        };
        if let Some((d, s)) = self.tilt {
            out.theta = s * self.st.x[d];
            out.theta_dot = s * self.st.v[d];
            out.theta_ddot = s * acc[d];
        }
        if let Some(g) = &self.rise {
            // y'' = -(x'^T G x' + x^T G x''), x'' relative to the ground (the slopes do not
            // see a rigid translation).
            let x = DVector::from_column_slice(&self.st.x);
            let v = DVector::from_column_slice(&self.st.v);
            let rel = DVector::from_vec(acc) - &self.influence * a_g;
            out.a_y = -(v.dot(&(g * &v)) + x.dot(&(g * rel)));
        }
        out
    }

    /// Carries `a` on the absorber floor besides its own mass: a rigid body's inertia matrix
    /// for the floor's sway and tilt, [[kg, kg m], [kg m, kg m^2]] (the tilt terms are ignored
    /// where the floor does not tilt). Replaces the last one given; [[0, 0], [0, 0]] removes it.
    /// An added-inertia partition: the coupling adds `a` times the floor's acceleration back to
    /// the absorber's force and moment, so the structure carries that inertia implicitly.
    pub fn set_added_inertia(&mut self, a: [[f64; 2]; 2]) -> SimResult<()> {
        let bad = |why: String| -> crate::error::SimError {
            crate::error::ConfigError::new("added inertia", format!("{a:?}"), why).into()
        };
        if a.iter().flatten().any(|x| !x.is_finite()) || a[0][0] < 0.0 || a[1][1] < 0.0 {
            return Err(bad("must be finite with non-negative diagonal".into()));
        }
        let mut m = self.m_own.clone();
        let f = self.floor;
        m[(f, f)] += a[0][0];
        if let Some((d, s)) = self.tilt {
            m[(d, d)] += a[1][1];
            m[(f, d)] += s * a[0][1];
            m[(d, f)] += s * a[1][0];
        }
        if m == self.m {
            return Ok(());
        }
        self.m_inv = inverse(&m).ok_or_else(|| bad("leaves the mass matrix not positive definite".into()))?;
        self.m = m;
        self.cache = None;
        Ok(())
    }

    /// Releases from rest in the first mode, scaled so the absorber floor is at `x0` (m).
    pub fn set_initial_displacement(&mut self, x0: f64) {
        let phi = self.mode_shapes();
        let col = phi.column(0);
        let s = x0 / col[self.floor];
        self.st.x = col.iter().map(|p| p * s).collect();
        self.st.v = vec![0.0; self.floors()];
    }

    /// The first mode as one degree of freedom at the absorber floor: (modal mass kg, modal
    /// stiffness N/m) of the mode shape scaled to 1 at that floor.
    pub fn first_mode_at_floor(&self) -> (f64, f64) {
        let phi = self.mode_shapes();
        let col = phi.column(0);
        let shape = col / col[self.floor];
        (
            (shape.transpose() * &self.m * &shape)[(0, 0)],
            (shape.transpose() * &self.k * &shape)[(0, 0)],
        )
    }

    /// This structure carrying a linear tuned mass damper on the absorber floor: `rigid_kg`
    /// added to the floor's mass, and one more degree of freedom (mass `tmd.mass_kg`) joined to
    /// the floor by a spring and a dashpot. The damper starts at the floor's displacement and
    /// velocity (at rest on it); the structure's own damping matrix is kept.
    pub fn with_tmd(&self, tmd: &AttachedTmd) -> Structure {
        let n = self.floors();
        let f = self.floor;
        let grow = |a: &DMatrix<f64>| {
            let mut b = DMatrix::zeros(n + 1, n + 1);
            b.view_mut((0, 0), (n, n)).copy_from(a);
            b
        };
        let (mut m, mut k, mut c) = (grow(&self.m), grow(&self.k), grow(&self.c));
        m[(f, f)] += tmd.rigid_mass_kg;
        m[(n, n)] = tmd.mass_kg;
        for (mat, v) in [(&mut k, tmd.stiffness_n_m), (&mut c, tmd.damping_n_s_m)] {
            mat[(f, f)] += v;
            mat[(n, n)] += v;
            mat[(f, n)] -= v;
            mat[(n, f)] -= v;
        }
        let m_inv = inverse(&m).expect("a positive mass matrix with a positive mass added");
        let mut influence = self.influence.clone();
        influence = influence.push(1.0);
        // The damper's own sway leaves the strip's slopes, so its row of G is zero.
        let rise = self.rise.as_ref().map(grow);
        let mut st = self.st.clone();
        st.x.push(st.x[f]);
        st.v.push(st.v[f]);
        Structure {
            m_own: m.clone(),
            m,
            c,
            k,
            m_inv,
            floor: f,
            tilt: self.tilt,
            influence,
            rise,
            sign_dof: self.sign_dof,
            st,
            cache: None,
        }
    }

    /// Displacement of the last degree of freedom relative to the absorber floor (m): the
    /// stroke of a damper added by `with_tmd`.
    pub fn last_relative_displacement(&self) -> f64 {
        self.st.x[self.floors() - 1] - self.st.x[self.floor]
    }

    /// Absolute acceleration of every floor under absorber force `f` (N) (m/s^2).
    pub fn absolute_accelerations(&self, f: f64) -> Vec<f64> {
        self.loaded_accelerations(f, 0.0)
    }

    /// Absolute accelerations of every degree of freedom under the absorber's force `f` (N)
    /// and moment `m_z` (N m) (m/s^2, rad/s^2).
    pub fn loaded_accelerations(&self, f: f64, m_z: f64) -> Vec<f64> {
        let x = DVector::from_column_slice(&self.st.x);
        let v = DVector::from_column_slice(&self.st.v);
        let mut load = -(&self.c * v) - &self.k * x;
        load[self.floor] += f;
        if let Some((d, s)) = self.tilt {
            load[d] += s * m_z;
        }
        (&self.m_inv * load).iter().cloned().collect()
    }

    /// Absolute acceleration of the absorber floor under absorber force `f` (N) (m/s^2).
    pub fn floor_acceleration(&self, f: f64) -> f64 {
        self.absolute_accelerations(f)[self.floor]
    }

    /// Advances `dt` (s): ground acceleration linear from `ag0` to `ag1` (m/s^2), absorber
    /// force `f` (N) on the absorber floor, constant over the step.
    pub fn step(&mut self, dt: f64, ag0: f64, ag1: f64, f: f64) {
        self.step_loaded(dt, ag0, ag1, f, 0.0)
    }

    /// As [`Structure::step`], with the absorber's moment `m_z` (N m) on a floor that tilts
    /// (ignored on one that does not).
    pub fn step_loaded(&mut self, dt: f64, ag0: f64, ag1: f64, f: f64, m_z: f64) {
        let n = self.floors();
        if self.cache.as_ref().map(|c| c.dt) != Some(dt) {
            self.cache = Some(self.discretise(dt));
        }
        let Some(Discrete { phi, g0, g1, .. }) = self.cache.as_ref() else {
            unreachable!("set above")
        };
        let mut z = DVector::zeros(2 * n);
        for i in 0..n {
            z[i] = self.st.x[i];
            z[n + i] = self.st.v[i];
        }
        let (u0, du) = if self.tilt.is_some() {
            (
                DVector::from_vec(vec![ag0, f, m_z]),
                DVector::from_vec(vec![ag1 - ag0, 0.0, 0.0]),
            )
        } else {
            (
                DVector::from_vec(vec![ag0, f]),
                DVector::from_vec(vec![ag1 - ag0, 0.0]),
            )
        };
        let z1 = phi * z + g0 * u0 + g1 * du;
        for i in 0..n {
            self.st.x[i] = z1[i];
            self.st.v[i] = z1[n + i];
        }
        self.st.time_s += dt;
    }

    /// Phi, Gamma0 (hold) and Gamma1 (ramp) for inputs u = (a_g, F) or (a_g, F, M_z).
    fn discretise(&self, dt: f64) -> Discrete {
        let n = self.floors();
        let nu = if self.tilt.is_some() { 3 } else { 2 };
        let s = 2 * n + 2 * nu;
        let mut big = DMatrix::zeros(s, s);
        let mk = -(&self.m_inv * &self.k);
        let mc = -(&self.m_inv * &self.c);
        for i in 0..n {
            big[(i, n + i)] = dt;
            for j in 0..n {
                big[(n + i, j)] = mk[(i, j)] * dt;
                big[(n + i, n + j)] = mc[(i, j)] * dt;
            }
            // Ground acceleration loads every degree of freedom by its influence: -r a_g.
            big[(n + i, 2 * n)] = -self.influence[i] * dt;
            big[(n + i, 2 * n + 1)] = self.m_inv[(i, self.floor)] * dt;
            if let Some((d, sign)) = self.tilt {
                big[(n + i, 2 * n + 2)] = sign * self.m_inv[(i, d)] * dt;
            }
        }
        for j in 0..nu {
            big[(2 * n + j, 2 * n + nu + j)] = 1.0;
        }
        let e = expm(&big);
        let phi = e.view((0, 0), (2 * n, 2 * n)).into_owned();
        let g0 = e.view((0, 2 * n), (2 * n, nu)).into_owned();
        let g1 = e.view((0, 2 * n + nu), (2 * n, nu)).into_owned();
        Discrete { dt, phi, g0, g1 }
    }
}

fn is_diagonal(m: &DMatrix<f64>) -> bool {
    let n = m.nrows();
    (0..n).all(|i| (0..n).all(|j| i == j || m[(i, j)] == 0.0))
}

/// M^-1: exact reciprocals for a diagonal mass matrix, else through its Cholesky factor.
fn inverse(m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if is_diagonal(m) {
        if m.diagonal().iter().any(|x| !(*x > 0.0 && x.is_finite())) {
            return None;
        }
        return Some(DMatrix::from_diagonal(&m.diagonal().map(|x| 1.0 / x)));
    }
    m.clone().cholesky().map(|c| c.inverse())
}

/// Undamped circular frequencies (rad/s, ascending) and mass-normalised modes of (M, K), each
/// signed so that degree of freedom `sign_dof` moves positively.
pub fn modes(m: &DMatrix<f64>, k: &DMatrix<f64>, sign_dof: usize) -> (DVector<f64>, DMatrix<f64>) {
    let n = m.nrows();
    let diagonal = is_diagonal(m);
    // A = L^-1 K L^-T with M = L L^T, modes L^-T v: for a diagonal M, L = diag(sqrt m).
    let (a, back) = if diagonal {
        let sm = DMatrix::from_diagonal(&m.diagonal().map(|x| 1.0 / x.sqrt()));
        (&sm * k * &sm, sm)
    } else {
        let l_inv = match m.clone().cholesky() {
            Some(c) => c.l().try_inverse().unwrap_or_else(|| DMatrix::zeros(n, n)),
            None => DMatrix::from_element(n, n, f64::NAN),
        };
        let a = &l_inv * k * l_inv.transpose();
        (a, l_inv.transpose())
    };
    let eig = SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut w = DVector::zeros(n);
    let mut phi = DMatrix::zeros(n, n);
    for (c, &i) in idx.iter().enumerate() {
        w[c] = eig.eigenvalues[i].max(0.0).sqrt();
        let mut col = &back * eig.eigenvectors.column(i);
        if col[sign_dof] < 0.0 {
            col = -col;
        }
        phi.set_column(c, &col);
    }
    (w, phi)
}

/// Matrix exponential by scaling and squaring of a Taylor series (small dense matrices).
pub fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let norm = a.iter().map(|x| x.abs()).fold(0.0, f64::max) * a.nrows() as f64;
    let mut sq = 0;
    let mut scale = 1.0;
    while norm * scale > 0.5 {
        scale *= 0.5;
        sq += 1;
    }
    let x = a * scale;
    let n = a.nrows();
    let mut term = DMatrix::identity(n, n);
    let mut sum = DMatrix::identity(n, n);
    for k in 1..=20 {
        term = &term * &x / k as f64;
        sum += &term;
    }
    for _ in 0..sq {
        sum = &sum * &sum;
    }
    sum
}

/// Each structure model's mass and stiffness matrices, its damping, the absorber's sway (and
/// tilt) degree of freedom, the ground's influence vector and the mode-sign degree of freedom:
/// a new model is one arm here.
fn parts(cfg: &StructureConfig) -> SimResult<Parts> {
    let ones = |n: usize| DVector::from_element(n, 1.0);
Ok(match cfg {
        StructureConfig::Sdof {
            mass_kg,
            stiffness_n_m,
            damping_ratio,
        } => Parts {
            m: DMatrix::from_element(1, 1, *mass_kg),
            k: DMatrix::from_element(1, 1, *stiffness_n_m),
            damping: Damping::Rule(DampingConfig::Modal {
                ratio: *damping_ratio,
            }),
            floor: 0,
            tilt: None,
            influence: ones(1),
            sign_dof: 0,
            rise: None,
        },
        StructureConfig::ShearBuilding {
            masses_kg,
            stiffnesses_n_m,
            damping,
            absorber_floor,
        } => {
            let n = masses_kg.len();
            let m = DMatrix::from_diagonal(&DVector::from_vec(masses_kg.clone()));
            let mut k = DMatrix::zeros(n, n);
            for i in 0..n {
                k[(i, i)] += stiffnesses_n_m[i];
                if i + 1 < n {
                    let kk = stiffnesses_n_m[i + 1];
                    k[(i, i)] += kk;
                    k[(i, i + 1)] -= kk;
                    k[(i + 1, i)] -= kk;
                }
            }
            Parts {
                m,
                k,
                damping: Damping::Rule(damping.clone()),
                floor: absorber_floor.unwrap_or(n) - 1,
                tilt: None,
                influence: ones(n),
                sign_dof: n - 1,
                rise: None,
            }
        }
        StructureConfig::Cantilever(b) => {
            let a = beam::assemble(b, 0.0);
            // Weight past the buckling load leaves no stiffness in the first mode.
            if a.k.clone().cholesky().is_none() {
                return Err(crate::error::ConfigError::new(
                    "structure.tip_mass_kg",
                    b.tip_mass_kg,
                    format!(
                        "the upright strip buckles under its load: {:.1} N on the tip plus its own weight, \
                         Euler's tip load pi^2 E I / (4 L^2) is {:.1} N; lighten the tip or set structure.gravity_m_s2 = 0",
                        a.tip_load_n,
                        beam::buckling_load(b)
                    ),
                )
                .into());
            }
            Parts {
                tilt: b.tilt.then_some((a.slope, -1.0)),
                rise: b.rise.then_some(a.slope_form),
                damping: Damping::Rule(b.damping.clone()),
                floor: a.sway,
                sign_dof: a.sway,
                m: a.m,
                k: a.k,
                influence: a.influence,
            }
        }
        StructureConfig::Matrices(g) => {
            let n = g.mass.len();
            let damping = match &g.damping {
                Some(c) => Damping::Matrix(rows(c)),
                None => Damping::Rule(g.damping_rule.clone()),
            };
            let r = g
                .ground_influence
                .as_ref()
                .map(|r| DVector::from_vec(r.clone()))
                .unwrap_or_else(|| ones(n));
            Parts {
                m: rows(&g.mass),
                k: rows(&g.stiffness),
                damping,
                floor: g.sway_dof - 1,
                tilt: g.tilt_dof.map(|d| (d - 1, 1.0)),
                influence: r,
                sign_dof: g.sway_dof - 1,
                rise: None,
            }
        }
    })
}

/// The damping matrix: given, or modal (C = M Phi diag(2 zeta w) Phi^T M with mass-normalised
/// modes), or Rayleigh through two chosen modes.
fn damping_matrix(
    damping: Damping,
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    omega: &DVector<f64>,
    phi: &DMatrix<f64>,
) -> SimResult<DMatrix<f64>> {
    let n = m.nrows();
    let bad = |f: &str, why: &str| -> crate::error::SimError {
        crate::error::ConfigError::new(f, "given", why.to_string()).into()
    };
    Ok(match damping {
        Damping::Matrix(c) => c,
        Damping::Rule(DampingConfig::Modal { ratio }) => {
            // C = M Phi diag(2 zeta w) Phi^T M with mass-normalised modes.
            let d = DMatrix::from_diagonal(&omega.map(|w| 2.0 * ratio * w));
            m * phi * d * phi.transpose() * m
        }
        Damping::Rule(DampingConfig::Rayleigh { ratio, modes }) => {
            if n >= 2 && (modes[0] > n || modes[1] > n) {
                return Err(bad(
                    "structure.damping.modes",
                    &format!("must be two different modes in [1, {n}]"),
                ));
            }
            let (wi, wj) = if n == 1 {
                (omega[0], omega[0])
            } else {
                (omega[modes[0] - 1], omega[modes[1] - 1])
            };
            let a = 2.0 * ratio * wi * wj / (wi + wj);
            let b = 2.0 * ratio / (wi + wj);
            m * a + k * b
        }
    })
}
