//! Architecture: the physics layers name no FMI, zenoh, C ABI, file or CLI machinery.
use std::path::Path;

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn physics_layers_know_nothing_of_fmi_zenoh_or_the_cli() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    // Foreign machinery no physics layer may name, and the layers above each one.
    let foreign = [
        "extern \"C\"",
        "zenoh",
        "fmi2",
        "std::fs",
        "clap",
        "anyhow",
        "crate::jobs",
    ];
    for (layer, above) in [
        ("dem", &["crate::absorber", "crate::structure"][..]),
        ("absorber", &[][..]),
        ("structure", &["crate::absorber"][..]),
        // The co-simulation models drive the physics; FMI and zenoh sit above them.
        ("variables", &["crate::host", "crate::cosim"][..]),
        ("cosim", &["crate::host", "crate::model_description"][..]),
    ] {
        let banned: Vec<&str> = foreign.iter().chain(above).copied().collect();
        let mut files = Vec::new();
        sources(&root.join(layer), &mut files);
        assert!(!files.is_empty());
        for f in files {
            // Code only: the docs may well say what a layer does not know.
            let text: String = std::fs::read_to_string(&f)
                .unwrap()
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n");
            for b in &banned {
                assert!(!text.contains(b), "{} mentions `{b}`", f.display());
            }
        }
    }
}

#[test]
fn the_fmu_crate_links_the_physics_only() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest = std::fs::read_to_string(root.join("fmu/Cargo.toml")).unwrap();
    let deps = manifest.split("[dependencies]").nth(1).unwrap();
    let names: Vec<&str> = deps
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && l.contains('='))
        .map(|l| l.split('=').next().unwrap().trim())
        .collect();
    assert_eq!(names, ["gsa"], "the FMU depends on the library alone");
    assert!(
        deps.contains("default-features = false"),
        "without the CLI and FMI-host features"
    );
    assert!(!names.iter().any(|n| n.contains("zenoh")));
}

#[test]
fn the_readme_api_snippet_is_the_crate_doc_example_that_cargo_test_doc_runs() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let start = readme.find("```rust\n").expect("the README has a Rust snippet") + 8;
    let snippet = &readme[start..start + readme[start..].find("```").unwrap()];
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let mut in_example = false;
    let mut example = String::new();
    for line in lib.lines().skip_while(|l| !l.starts_with("//! # Example")) {
        let l = line.strip_prefix("//!").unwrap_or("").strip_prefix(' ').unwrap_or("");
        if l.starts_with("```") {
            if in_example {
                break;
            }
            in_example = true;
        } else if in_example {
            example.push_str(l);
            example.push('\n');
        }
    }
    assert_eq!(snippet, example, "README.md and src/lib.rs's example differ");
}
