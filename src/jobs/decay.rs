//! `gsa decay`: free decay of a structure carrying the absorber; and the coupled runner every
//! structure job shares.

use super::*;

/// `gsa decay`: free decay of a structure carrying the absorber.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecayJob {
    /// The absorber.
    pub absorber: AbsorberConfig,
    /// The structure (default: the lab prototype's steel strip).
    pub structure: StructureConfig,
    /// Run settings.
    pub decay: DecaySettings,
}

/// Free-decay settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecaySettings {
    /// Initial displacement of the absorber floor, first mode, from rest (m). Default 0.065.
    pub initial_displacement_m: f64,
    /// Duration (s). Default 20.
    pub duration_s: f64,
    /// Communication step between structure and absorber (s). Default 1e-3.
    pub comm_step_s: f64,
    /// Carry the absorber (false: the bare structure). Default true.
    pub with_absorber: bool,
    /// The added-inertia partition of the exchange (docs/model.md section 8): the structure
    /// carries the absorber frozen rigid and the absorber's load comes back without that
    /// inertia's reaction, which keeps a tilting floor lighter than the swung absorber stable.
    /// Default false (the plain explicit exchange, one step apart).
    pub added_inertia: bool,
}

impl Default for DecaySettings {
    fn default() -> Self {
        DecaySettings {
            initial_displacement_m: 0.065,
            duration_s: 20.0,
            comm_step_s: 1e-3,
            with_absorber: true,
            added_inertia: false,
        }
    }
}

/// Damping ratios from the log decrement over windows of 1, 2 and 3 cycles, starting at each
/// positive peak in turn (-).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ZetaWindows {
    /// 2 pi zeta = ln(x_i / x_{i+1}).
    pub cycles_1: Vec<f64>,
    /// 2 pi zeta = ln(x_i / x_{i+2}) / 2.
    pub cycles_2: Vec<f64>,
    /// 2 pi zeta = ln(x_i / x_{i+3}) / 3.
    pub cycles_3: Vec<f64>,
}

/// Result of `gsa decay`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct DecaySummary {
    /// Successive positive peaks of the absorber floor displacement (m).
    pub peaks_m: Vec<f64>,
    /// Their times (s).
    pub peak_times_s: Vec<f64>,
    /// Log-decrement damping ratios.
    pub zeta_log_decrement: ZetaWindows,
    /// The lab's figures, as the studies report them: the first 1, 2, 3 cycles from the
    /// release, on either side (-).
    pub first_cycles: analysis::FirstCycles,
    /// Structural energy lost between successive positive peaks (J).
    pub energy_per_cycle_j: Vec<f64>,
    /// First natural frequency of the bare structure (Hz).
    pub structure_freq_hz: f64,
    /// Frequency of the absorber floor's motion, from zero crossings (Hz).
    pub measured_freq_hz: Option<f64>,
    /// Small-amplitude frequency of the container on its track, rolling inertia included,
    /// sqrt(m_c g / (m_eff L)) / 2 pi (Hz).
    pub absorber_freq_hz: Option<f64>,
    /// Absorber mass over structure mass (-).
    pub mass_ratio: f64,
    /// Absorber mass m_tot (kg).
    pub absorber_mass_kg: f64,
    /// Run figures (zero without an absorber).
    #[serde(flatten)]
    pub stats: RunStats,
}

/// Time series of a coupled run.
#[derive(Clone, Debug, Default)]
pub struct CoupledSeries {
    /// Samples.
    pub samples: Vec<coupling::Sample>,
}

impl CoupledSeries {
    /// Columns of `rows`.
    pub fn header() -> Vec<&'static str> {
        let mut h = vec![
            "t_s",
            "floor_displacement_m",
            "floor_acceleration_m_s2",
            "ground_acceleration_m_s2",
            "floor_tilt_rad",
        ];
        h.extend_from_slice(&ABSORBER_COLUMNS[1..]);
        h
    }
    /// CSV rows.
    pub fn rows(&self) -> impl Iterator<Item = Vec<f64>> + '_ {
        self.samples.iter().map(|s| {
            let mut r = vec![
                s.t_s,
                s.floor_displacement_m,
                s.floor_acceleration_m_s2,
                s.ground_acceleration_m_s2,
                s.floor_tilt_rad,
            ];
            r.extend_from_slice(&absorber_row(&s.absorber)[1..]);
            r
        })
    }
    /// (t, floor displacement) points.
    pub fn displacement(&self) -> Vec<(f64, f64)> {
        self.samples
            .iter()
            .map(|s| (s.t_s, s.floor_displacement_m))
            .collect()
    }
}

/// Checks a free-decay job (settings, structure, absorber) without running anything.
pub fn check_decay(job: &DecayJob) -> Result<()> {
    let d = &job.decay;
    positive("decay.duration_s", d.duration_s)?;
    positive("decay.comm_step_s", d.comm_step_s)?;
    if !d.initial_displacement_m.is_finite() || d.initial_displacement_m.abs() > 100.0 {
        return Err(ConfigError::new(
            "decay.initial_displacement_m",
            d.initial_displacement_m,
            "must be finite, |x0| <= 100 m",
        )
        .into());
    }
    job.structure.validate()?;
    job.absorber.validate()?;
    Ok(())
}

/// The absorber at rest on the structure's floor as the structure is released: on a floor that
/// tilts, at the tilted track's lowest point with its charge settled under the tilted gravity
/// (`initial.tilt_rad` from the structure; a different value given is refused, not replaced).
pub(crate) fn absorber_on(s: &Structure, cfg: &AbsorberConfig) -> Result<Absorber> {
    let tilt = s.floor_tilt();
    let given = cfg.initial.tilt_rad;
    if given != 0.0 && given != tilt {
        return Err(ConfigError::new(
            "absorber.initial.tilt_rad",
            given,
            format!("a coupled run takes it from the structure at release ({tilt:.6} rad): leave it out"),
        )
        .into());
    }
    let mut c = cfg.clone();
    c.initial.tilt_rad = tilt;
    Ok(Absorber::new(&c)?)
}

/// The structure as it stands with the absorber on it: a cantilever with no carried mass given
/// carries the absorber's weight (container plus the charge asked for) on its tip.
pub fn carrying(structure: &StructureConfig, absorber: &AbsorberConfig) -> StructureConfig {
    match structure {
        StructureConfig::Cantilever(b) if b.carried_mass_kg.is_none() => {
            StructureConfig::Cantilever(crate::config::CantileverConfig {
                carried_mass_kg: Some(
                    absorber.container.mass_kg + crate::absorber::charge::asked_mass(absorber),
                ),
                ..b.clone()
            })
        }
        other => other.clone(),
    }
}

/// Runs a free decay.
pub fn decay(job: &DecayJob, progress: Progress) -> JobResult<DecaySummary, CoupledSeries> {
    decay_seen(job, progress, None)
}

/// As [`decay`], with VTK snapshots of the charge into `snaps` when given.
pub fn decay_seen(
    job: &DecayJob,
    progress: Progress,
    snaps: Option<&mut Snapshots>,
) -> JobResult<DecaySummary, CoupledSeries> {
    check_decay(job)?;
    let d = &job.decay;
    let mut s = Structure::new(&if d.with_absorber {
        carrying(&job.structure, &job.absorber)
    } else {
        job.structure.clone()
    })?;
    s.set_initial_displacement(d.initial_displacement_m);
    let mut absorber = if d.with_absorber {
        Some(absorber_on(&s, &job.absorber)?)
    } else {
        None
    };
    let steps0 = absorber.as_ref().map(|a| a.dem_steps()).unwrap_or(0);
    let t0 = Instant::now();
    let floor = s.absorber_floor();
    let series = coupled(
        &mut s,
        absorber.as_mut(),
        &|_| 0.0,
        d.comm_step_s,
        d.duration_s,
        coupling::Options {
            added_inertia: d.added_inertia,
        },
        progress,
        snaps,
    )?;
    let t: Vec<f64> = series.samples.iter().map(|x| x.t_s).collect();
    let x: Vec<f64> = series
        .samples
        .iter()
        .map(|x| x.floor_displacement_m)
        .collect();
    let peaks = analysis::positive_peaks(&t, &x);
    let pk: Vec<f64> = peaks.iter().map(|p| p.1).collect();
    // At a peak the structure is momentarily at rest: its energy is the first mode's strain
    // energy, k_1 x^2 / 2 with the modal stiffness referred to the absorber floor.
    let phi = s.mode_shapes();
    let col = phi.column(0);
    let shape = col / col[floor];
    let k_modal = (shape.transpose() * s.stiffness_matrix() * &shape)[(0, 0)];
    let mut energy = Vec::new();
    for w in pk.windows(2) {
        energy.push(0.5 * k_modal * (w[0] * w[0] - w[1] * w[1]));
    }
    let win = |n: usize| {
        (0..pk.len())
            .filter_map(|i| analysis::log_decrement_zeta(&pk, i, n))
            .collect::<Vec<f64>>()
    };
    let summary = DecaySummary {
        peaks_m: pk.clone(),
        peak_times_s: peaks.iter().map(|p| p.0).collect(),
        zeta_log_decrement: ZetaWindows {
            cycles_1: win(1),
            cycles_2: win(2),
            cycles_3: win(3),
        },
        first_cycles: analysis::first_cycles(&t, &x),
        energy_per_cycle_j: energy,
        structure_freq_hz: s.frequencies_hz()[0],
        measured_freq_hz: analysis::zero_crossing_frequency(&t, &x),
        absorber_freq_hz: crate::absorber::container_frequency(&job.absorber),
        mass_ratio: absorber
            .as_ref()
            .map(|a| a.total_mass() / s.total_mass())
            .unwrap_or(0.0),
        absorber_mass_kg: absorber.as_ref().map(|a| a.total_mass()).unwrap_or(0.0),
        stats: absorber
            .as_ref()
            .map(|a| stats(a, steps0, t0))
            .unwrap_or_default(),
    };
    progress(1.0);
    Ok((summary, series))
}

/// A coupled run sampled at every communication step, with progress; on a fault, the samples
/// up to it come back with the error.
pub(super) fn coupled(
    s: &mut Structure,
    absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    opts: coupling::Options,
    progress: Progress,
    mut snaps: Option<&mut Snapshots>,
) -> std::result::Result<CoupledSeries, Failed<CoupledSeries>> {
    let mut series = CoupledSeries::default();
    let n = (duration / dt).round().max(1.0);
    #[cfg_attr(not(feature = "vtk"), allow(unused_mut))]
    let mut failed: Option<crate::error::Error> = None;
    let done = coupling::run_with(s, absorber, ground, dt, duration, opts, |smp, _, a| {
        series.samples.push(*smp);
        if series.samples.len() % 200 == 0 {
            progress(series.samples.len() as f64 / n);
        }
        #[cfg(feature = "vtk")]
        if let (Some(w), Some(a)) = (snaps.as_deref_mut(), a) {
            if let Err(e) = w.offer(a) {
                failed = Some(e);
                return false;
            }
        }
        #[cfg(not(feature = "vtk"))]
        let _ = (&mut snaps, a);
        true
    });
    match done.map_err(crate::error::Error::from).and_then(|()| failed.map_or(Ok(()), Err)) {
        Ok(()) => Ok(series),
        Err(error) => Err(Failed {
            error,
            partial: series,
        }),
    }
}

// ---------------------------------------------------------------------------------------------
// Drum
