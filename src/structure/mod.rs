//! Linear structures that carry the absorber: an SDOF oscillator and an n-storey shear
//! building, driven by ground acceleration and by the absorber's force at one floor.
//!
//! Equations (floor displacements x relative to the ground, m):
//!   M x'' + C x' + K x = -M 1 a_g(t) + e_f F(t)
//! stepped exactly (matrix exponential of the state-space system) for a ground acceleration
//! linear over the step and an absorber force constant over the step, which is exactly the
//! step-averaged force the absorber returns. No period error, no numerical damping.
//! The absolute acceleration of floor f is (M^-1 (-C x' - K x + e_f F))_f. SI units.

use crate::config::{DampingConfig, StructureConfig};
use crate::error::Result;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// State of a structure (restorable).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StructureState {
    /// Time (s).
    pub time_s: f64,
    /// Floor displacements relative to the ground (m).
    pub x: Vec<f64>,
    /// Floor velocities relative to the ground (m/s).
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
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    m_inv: DMatrix<f64>,
    floor: usize,
    st: StructureState,
    cache: Option<Discrete>,
}

impl Structure {
    /// Builds the matrices from a validated configuration.
    pub fn new(cfg: &StructureConfig) -> Result<Self> {
        cfg.validate()?;
        let (m, k, floor, damping) = match cfg {
            StructureConfig::Sdof {
                mass_kg,
                stiffness_n_m,
                damping_ratio,
            } => (
                DMatrix::from_element(1, 1, *mass_kg),
                DMatrix::from_element(1, 1, *stiffness_n_m),
                0,
                DampingConfig::Modal {
                    ratio: *damping_ratio,
                },
            ),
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
                (m, k, absorber_floor.unwrap_or(n) - 1, damping.clone())
            }
        };
        let n = m.nrows();
        let m_inv = DMatrix::from_diagonal(&m.diagonal().map(|x| 1.0 / x));
        let (omega, phi) = modes(&m, &k);
        let c = match damping {
            DampingConfig::Modal { ratio } => {
                // C = M Phi diag(2 zeta w) Phi^T M with mass-normalised modes.
                let d = DMatrix::from_diagonal(&omega.map(|w| 2.0 * ratio * w));
                &m * &phi * d * phi.transpose() * &m
            }
            DampingConfig::Rayleigh { ratio, modes } => {
                let (wi, wj) = if n == 1 {
                    (omega[0], omega[0])
                } else {
                    (omega[modes[0] - 1], omega[modes[1] - 1])
                };
                let a = 2.0 * ratio * wi * wj / (wi + wj);
                let b = 2.0 * ratio / (wi + wj);
                &m * a + &k * b
            }
        };
        Ok(Structure {
            m,
            c,
            k,
            m_inv,
            floor,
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
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.m.diagonal().sum()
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
        modes(&self.m, &self.k)
            .0
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
    /// Mass-normalised mode shapes as columns.
    pub fn mode_shapes(&self) -> DMatrix<f64> {
        modes(&self.m, &self.k).1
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
        let m_inv = DMatrix::from_diagonal(&m.diagonal().map(|x| 1.0 / x));
        let mut st = self.st.clone();
        st.x.push(st.x[f]);
        st.v.push(st.v[f]);
        Structure {
            m,
            c,
            k,
            m_inv,
            floor: f,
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
        let x = DVector::from_column_slice(&self.st.x);
        let v = DVector::from_column_slice(&self.st.v);
        let mut load = -(&self.c * v) - &self.k * x;
        load[self.floor] += f;
        (&self.m_inv * load).iter().cloned().collect()
    }

    /// Absolute acceleration of the absorber floor under absorber force `f` (N) (m/s^2).
    pub fn floor_acceleration(&self, f: f64) -> f64 {
        self.absolute_accelerations(f)[self.floor]
    }

    /// Advances `dt` (s): ground acceleration linear from `ag0` to `ag1` (m/s^2), absorber
    /// force `f` (N) on the absorber floor, constant over the step.
    pub fn step(&mut self, dt: f64, ag0: f64, ag1: f64, f: f64) {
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
        let u0 = DVector::from_vec(vec![ag0, f]);
        let du = DVector::from_vec(vec![ag1 - ag0, 0.0]);
        let z1 = phi * z + g0 * u0 + g1 * du;
        for i in 0..n {
            self.st.x[i] = z1[i];
            self.st.v[i] = z1[n + i];
        }
        self.st.time_s += dt;
    }

    /// Phi, Gamma0 (hold) and Gamma1 (ramp) for inputs u = (a_g, F).
    fn discretise(&self, dt: f64) -> Discrete {
        let n = self.floors();
        let s = 2 * n + 4;
        let mut big = DMatrix::zeros(s, s);
        let mk = -(&self.m_inv * &self.k);
        let mc = -(&self.m_inv * &self.c);
        for i in 0..n {
            big[(i, n + i)] = dt;
            for j in 0..n {
                big[(n + i, j)] = mk[(i, j)] * dt;
                big[(n + i, n + j)] = mc[(i, j)] * dt;
            }
            big[(n + i, 2 * n)] = -dt; // ground acceleration loads every floor: -1 a_g
        }
        big[(n + self.floor, 2 * n + 1)] = self.m_inv[(self.floor, self.floor)] * dt;
        big[(2 * n, 2 * n + 2)] = 1.0;
        big[(2 * n + 1, 2 * n + 3)] = 1.0;
        let e = expm(&big);
        let phi = e.view((0, 0), (2 * n, 2 * n)).into_owned();
        let g0 = e.view((0, 2 * n), (2 * n, 2)).into_owned();
        let g1 = e.view((0, 2 * n + 2), (2 * n, 2)).into_owned();
        Discrete { dt, phi, g0, g1 }
    }
}

/// Undamped circular frequencies (rad/s, ascending) and mass-normalised modes of (M, K).
pub fn modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let s = m.diagonal().map(|x| 1.0 / x.sqrt());
    let sm = DMatrix::from_diagonal(&s);
    let a = &sm * k * &sm;
    let eig = SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let n = idx.len();
    let mut w = DVector::zeros(n);
    let mut phi = DMatrix::zeros(n, n);
    for (c, &i) in idx.iter().enumerate() {
        w[c] = eig.eigenvalues[i].max(0.0).sqrt();
        let mut col = &sm * eig.eigenvectors.column(i);
        // Sign convention: the top floor moves positively.
        if col[n - 1] < 0.0 {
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
