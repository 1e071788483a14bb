//! `gsa tune`: thin over `gsa::study::tune` and `gsa::study::tmd`.

use anyhow::{Context, Result};
use std::path::PathBuf;

/// `gsa tune`: the track radius for a target frequency, mass ratios and the TMD baseline.
pub fn tune(
    frequency: Option<f64>,
    absorber: Option<PathBuf>,
    structure: Option<PathBuf>,
    measure: bool,
    json: bool,
) -> Result<()> {
    use gsa::study::{tmd, tune};
    #[derive(serde::Deserialize, Default)]
    #[serde(default)]
    struct File {
        absorber: gsa::config::AbsorberConfig,
        structure: Option<gsa::config::StructureConfig>,
    }
    let read =
        |p: &PathBuf| -> Result<File> { Ok(gsa::jobs::read_toml(&p.display().to_string())?) };
    let file = absorber.as_ref().map(read).transpose()?.unwrap_or_default();
    let scfg = match (&structure, file.structure.clone()) {
        (Some(p), _) => read(p)?.structure.context("no [structure] table")?,
        (None, Some(s)) => s,
        (None, None) => gsa::config::StructureConfig::default(),
    };
    let s = gsa::structure::Structure::new(&scfg)?;
    let f_s = s.frequencies_hz()[0];
    let phi = s.mode_shapes();
    let col = phi.column(0) / phi[(s.absorber_floor(), 0)];
    let modal_mass = (col.transpose() * s.mass_matrix() * &col)[(0, 0)];
    let target = frequency.unwrap_or(f_s);
    let t = tune::tune(&file.absorber, target)?;
    let mu = t.total_mass_kg / modal_mass;
    // The rolling device equals a TMD of mass m_tot^2 / B on m_tot - m_tot^2 / B of dead mass
    // (gsa::study::case); the ratio uses the modal mass with that dead mass on it.
    let m_d = t.total_mass_kg * t.total_mass_kg / t.effective_mass_kg;
    let mu_eff = m_d / (modal_mass + t.total_mass_kg - m_d);
    let zeta_s = scfg.damping_ratio().unwrap_or(0.0);
    let baselines = [
        ("random ground (Warburton)", tmd::random_ground(mu_eff)),
        (
            "harmonic force (Nishihara-Asami)",
            tmd::harmonic_force(mu_eff),
        ),
        ("seismic (Sadek et al.)", tmd::sadek(mu_eff, zeta_s)),
    ];
    let measured = if measure {
        Some(tune::tune_measured(&file.absorber, target, 2)?)
    } else {
        None
    };
    let summary = serde_json::json!({
        "structure_frequency_hz": f_s, "modal_mass_kg": modal_mass, "target_hz": target,
        "tuned": t, "mass_ratio": mu, "equivalent_tmd_mass_kg": m_d, "effective_mass_ratio": mu_eff,
        "tmd": baselines.iter().map(|(n, b)| serde_json::json!({"excitation": n, "tuning": b,
            "target_hz": b.frequency_ratio * f_s})).collect::<Vec<_>>(),
        "measured": measured.map(|(r, f)| serde_json::json!({"radius_m": r, "frequency_hz": f})),
    });
    if json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    println!(
        "structure: first mode {f_s:.4} Hz, modal mass {modal_mass:.4} kg at the absorber floor"
    );
    println!(
        "charge {:.4} kg, centre {:.4} m below the axis; m_tot {:.4} kg (mu {mu:.4}), rolling mass B {:.4} kg, equivalent TMD mass m_tot^2/B {m_d:.4} kg (mu_eff {mu_eff:.4})",
        t.charge.mass_kg, t.charge.depth_m, t.total_mass_kg, t.effective_mass_kg
    );
    println!(
        "track radius for {target:.4} Hz: empty container {:.4} m; charge sliding {:.4} m; charge rigid {}",
        t.radius_empty_m,
        t.radius_sliding_m,
        t.radius_rigid_m.map_or(
            format!(
                "none (a rigid charge rocks the container at {:.3} Hz or more)",
                t.rocking_floor_hz
            ),
            |r| format!("{r:.4} m")
        )
    );
    for (n, b) in &baselines {
        println!(
            "equivalent TMD, {n}: f = {:.4} ({:.4} Hz), zeta = {:.4}",
            b.frequency_ratio,
            b.frequency_ratio * f_s,
            b.damping_ratio
        );
    }
    if let Some((r, f)) = measured {
        println!("measured (free roll from 0.02 rad): {f:.4} Hz on a {r:.4} m track");
    }
    Ok(())
}
