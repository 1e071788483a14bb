//! ShearBuilding behind a slave: storeys, masses, stiffnesses and modal damping ratio ->
//! [`Structure`]; ground acceleration (linear over the step with its derivative) and the
//! absorber's roof force (held) -> one exact step. SI units.

use super::Model;
use crate::config::{DampingConfig, StructureConfig};
use crate::error::{Error, Result};
use crate::structure::Structure;
use crate::variables::building::{MAX_STOREYS, MODEL};
use nalgebra::DVector;

/// The structure configuration the parameter values describe.
pub fn config(values: &[f64]) -> StructureConfig {
    let p = |name: &str| values[MODEL.index(name)];
    let n = (p("storeys") as usize).clamp(1, MAX_STOREYS);
    StructureConfig::ShearBuilding {
        masses_kg: (1..=n).map(|i| p(&format!("m_{i}"))).collect(),
        stiffnesses_n_m: (1..=n).map(|i| p(&format!("k_{i}"))).collect(),
        damping: DampingConfig::Modal {
            ratio: p("damping_ratio"),
        },
        absorber_floor: None,
    }
}

struct BuildingModel {
    s: Structure,
}

pub(super) fn build(values: &[f64], log: &mut (dyn FnMut(&str) + Send)) -> Result<Box<dyn Model>> {
    let cfg = config(values);
    let s = Structure::new(&cfg)
        .map_err(|e| e.renamed(|f| format!("parameters of ShearBuilding ({f})")))?;
    let mut s = s;
    let x0 = values[MODEL.index("initial_roof_displacement")];
    if x0 != 0.0 {
        s.set_initial_displacement(x0);
    }
    let f: Vec<String> = s
        .frequencies_hz()
        .iter()
        .map(|f| format!("{f:.4}"))
        .collect();
    log(&format!(
        "{} storeys, natural frequencies {} Hz",
        s.floors(),
        f.join(", ")
    ));
    Ok(Box::new(BuildingModel { s }))
}

fn idx(name: &str) -> usize {
    MODEL.index(name)
}

impl Model for BuildingModel {
    fn step(&mut self, h: f64, values: &mut [f64], ders: &[f64]) -> Result<()> {
        let ia = idx("a_g");
        let ag0 = values[ia];
        let ag1 = ag0 + ders[ia] * h;
        self.s.step(h, ag0, ag1, values[idx("F_absorber")]);
        if self
            .s
            .state()
            .x
            .iter()
            .chain(&self.s.state().v)
            .any(|x| !x.is_finite())
        {
            return Err(Error::diverged(self.s.state().time_s, "non-finite floor displacement"));
        }
        self.outputs(values);
        Ok(())
    }

    fn outputs(&self, values: &mut [f64]) {
        let f = values[idx("F_absorber")];
        let st = self.s.state();
        let n = self.s.floors();
        values[idx("a_roof")] = self.s.floor_acceleration(f);
        values[idx("x_roof")] = st.x[n - 1];
        values[idx("v_roof")] = st.v[n - 1];
        let x = DVector::from_column_slice(&st.x);
        let v = DVector::from_column_slice(&st.v);
        let restoring = self.s.stiffness_matrix() * x + self.s.damping_matrix() * v;
        values[idx("base_shear")] = restoring.sum();
        for i in 0..MAX_STOREYS {
            values[idx(&format!("x_{}", i + 1))] = st.x.get(i).copied().unwrap_or(0.0);
        }
    }

    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(self.s.state()).expect("structure state serialises")
    }

    fn load(&mut self, bytes: &[u8]) -> Result<()> {
        super::load_structure(&mut self.s, bytes, "ShearBuilding state", "storey count")
    }
}

/// A model rebuilt from its parameter values and a saved state (building it is cheap).
pub(super) fn restore(values: &[f64], bytes: &[u8]) -> Result<Box<dyn Model>> {
    let mut m = build(values, &mut |_| {})?;
    m.load(bytes)?;
    Ok(m)
}
