//! Cantilever behind a slave: strip geometry, material, elements, tip mass and modal damping
//! ratio -> [`Structure`]; ground acceleration (linear over the step with its derivative) and
//! the absorber's force and moment at the tip (held) -> one exact step. SI units.

use super::Model;
use crate::config::{CantileverConfig, DampingConfig, StructureConfig};
use crate::error::{Error, Result};
use crate::structure::Structure;
use crate::variables::cantilever::MODEL;
use nalgebra::DVector;

/// The structure configuration the parameter values describe.
pub fn config(values: &[f64]) -> StructureConfig {
    let p = |name: &str| values[MODEL.index(name)];
    StructureConfig::Cantilever(CantileverConfig {
        length_m: p("length"),
        width_m: p("width"),
        thickness_m: p("thickness"),
        youngs_modulus_pa: p("youngs_modulus"),
        density_kg_m3: p("density"),
        elements: p("elements") as usize,
        tip_mass_kg: p("tip_mass"),
        tip_rotary_inertia_kg_m2: p("tip_rotary_inertia"),
        damping: DampingConfig::Modal {
            ratio: p("damping_ratio"),
        },
        tilt: true,
        rise: true,
        gravity_m_s2: p("gravity"),
        carried_mass_kg: Some(p("carried_mass")),
    })
}

struct CantileverModel {
    s: Structure,
}

fn idx(name: &str) -> usize {
    MODEL.index(name)
}

pub(super) fn build(values: &[f64], log: &mut (dyn FnMut(&str) + Send)) -> Result<Box<dyn Model>> {
    let mut s = Structure::new(&config(values))
        .map_err(|e| e.renamed(|f| format!("parameters of Cantilever ({f})")))?;
    let x0 = values[idx("initial_tip_displacement")];
    if x0 != 0.0 {
        s.set_initial_displacement(x0);
    }
    let f = s.frequencies_hz();
    log(&format!(
        "{} elements, first natural frequencies {} Hz",
        s.floors() / 2,
        f.iter().take(3).map(|f| format!("{f:.4}")).collect::<Vec<_>>().join(", ")
    ));
    Ok(Box::new(CantileverModel { s }))
}

impl Model for CantileverModel {
    fn step(&mut self, h: f64, values: &mut [f64], ders: &[f64]) -> Result<()> {
        let ia = idx("a_g");
        let ag0 = values[ia];
        let ag1 = ag0 + ders[ia] * h;
        let (f, m) = (values[idx("F_absorber")], values[idx("M_absorber")]);
        self.s.step_loaded(h, ag0, ag1, f, m);
        let st = self.s.state();
        if st.x.iter().chain(&st.v).any(|x| !x.is_finite()) {
            return Err(Error::diverged(st.time_s, "non-finite displacement of the strip"));
        }
        self.outputs(values);
        Ok(())
    }

    fn outputs(&self, values: &mut [f64]) {
        let (f, m) = (values[idx("F_absorber")], values[idx("M_absorber")]);
        let mount = self.s.mount(f, m, values[idx("a_g")]);
        let st = self.s.state();
        let tip = self.s.absorber_floor();
        values[idx("a_tip")] = mount.a_x;
        values[idx("x_tip")] = st.x[tip];
        values[idx("v_tip")] = st.v[tip];
        values[idx("theta")] = mount.theta;
        values[idx("theta_dot")] = mount.theta_dot;
        values[idx("theta_ddot")] = mount.theta_ddot;
        values[idx("a_y_tip")] = mount.a_y;
        values[idx("y_tip")] = self.s.floor_rise();
        let x = DVector::from_column_slice(&st.x);
        let v = DVector::from_column_slice(&st.v);
        let restoring = self.s.stiffness_matrix() * x + self.s.damping_matrix() * v;
        // The sways' rows: the horizontal force the strip passes to its clamp.
        values[idx("base_shear")] = restoring.iter().step_by(2).sum();
    }

    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(self.s.state()).expect("structure state serialises")
    }

    fn load(&mut self, bytes: &[u8]) -> Result<()> {
        super::load_structure(&mut self.s, bytes, "Cantilever state", "element count")
    }
}

/// A model rebuilt from its parameter values and a saved state (building it is cheap).
pub(super) fn restore(values: &[f64], bytes: &[u8]) -> Result<Box<dyn Model>> {
    let mut m = build(values, &mut |_| {})?;
    m.load(bytes)?;
    Ok(m)
}
