//! What ships: the variable tables, the committed modelDescription files, the binary's exports
//! and its glibc floor.

use super::fmu;
use gsa::variables::{Causality, models};
use std::path::Path;
use std::process::Command;

#[test]
fn variable_tables_are_consistent_and_defaults_are_the_lab_prototype() {
    for m in models() {
        m.check_table()
            .unwrap_or_else(|e| panic!("{}: {e}", m.identifier));
        assert!(m.variables.iter().any(|v| v.causality == Causality::Input));
    }
    assert_ne!(models()[0].guid(), models()[1].guid());
    // The absorber's start values are the library's defaults: the lab prototype at 1 % fill.
    let from_table = gsa::cosim::absorber_config(&models()[0].start_values());
    let mut expected = gsa::config::AbsorberConfig::default();
    expected.charge.fill_level = Some(0.01);
    assert_eq!(from_table, expected);
}

#[test]
fn committed_model_descriptions_are_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    for m in models() {
        let p = dir.join(format!("{}.xml", m.identifier));
        let committed = std::fs::read_to_string(&p).unwrap_or_default();
        assert!(
            committed == gsa::model_description::write(m),
            "{} is stale: regenerate with `cargo run --release -- fmu xml`",
            p.display()
        );
        // And the reader takes back what the writer wrote.
        let d = gsa::model_description::reader::parse(&committed).unwrap();
        assert_eq!(d.guid, m.guid());
        assert_eq!(d.variables.len(), m.variables.len());
        for (a, b) in d.variables.iter().zip(m.variables) {
            assert_eq!((a.name.as_str(), a.vr), (b.name, b.vr));
        }
    }
}

fn tool_output(tool: &str, args: &[&str], so: &Path) -> String {
    let out = Command::new(tool)
        .args(args)
        .arg(so)
        .output()
        .unwrap_or_else(|e| panic!("{tool} (binutils) is needed: {e}"));
    assert!(out.status.success(), "{tool} failed");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn fmu_binaries_export_exactly_the_fmi2_functions_and_need_glibc_2_17_at_most() {
    for name in ["GranularAbsorber", "ShearBuilding"] {
        let f = gsa::host::Fmu::open(fmu(name)).unwrap();
        let so = f.dir().join(format!("binaries/linux64/{name}.so"));
        let syms = tool_output("nm", &["-D", "--defined-only", "--format=posix"], &so);
        let mut exported: Vec<&str> = syms
            .lines()
            .filter(|l| l.split_whitespace().nth(1).is_some_and(|t| t == "T"))
            .filter_map(|l| l.split_whitespace().next())
            .collect();
        exported.sort_unstable();
        let mut expected = gsa::host::FMI2_CS_FUNCTIONS.to_vec();
        expected.sort_unstable();
        assert_eq!(exported, expected, "{name}: exported functions");
        let dynsym = tool_output("objdump", &["-T"], &so);
        let highest = dynsym
            .split(|c: char| c.is_whitespace() || c == '(' || c == ')')
            .filter_map(|w| w.strip_prefix("GLIBC_"))
            .filter_map(|v| {
                let mut it = v.split('.').map(|x| x.parse::<u32>().ok());
                Some((it.next()??, it.next().flatten().unwrap_or(0)))
            })
            .max()
            .expect("the binary links glibc");
        assert!(
            highest <= (2, 17),
            "{name} needs GLIBC_{}.{}",
            highest.0,
            highest.1
        );
    }
}
