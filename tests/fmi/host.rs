//! The FMI host's unpacking of archives it did not make: a fresh private folder per FMU, a cap
//! on the unpacked size, entries that would leave the folder and modelIdentifiers that are not
//! plain names refused.

use super::fmu;
use gsa::host::{Fmu, valid_model_identifier};
use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("host")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A zip of `entries` (name, bytes), deflated.
fn zip_of(path: &Path, entries: &[(&str, Vec<u8>)]) {
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for (name, bytes) in entries {
        z.start_file(*name, opts).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap();
}

fn model_description() -> String {
    let md = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/GranularAbsorber.xml");
    std::fs::read_to_string(md).unwrap()
}

#[test]
fn each_fmu_unpacks_into_a_fresh_private_folder_removed_with_it() {
    let a = Fmu::open(fmu("GranularAbsorber")).unwrap();
    let b = Fmu::open(fmu("GranularAbsorber")).unwrap();
    assert_ne!(a.dir(), b.dir(), "two opens shared a folder");
    for f in [&a, &b] {
        let meta = std::fs::metadata(f.dir()).unwrap();
        assert_eq!(
            meta.permissions().mode() & 0o777,
            0o700,
            "{}",
            f.dir().display()
        );
        assert!(f.dir().starts_with(std::env::temp_dir()));
        assert!(
            f.dir()
                .join("binaries/linux64/GranularAbsorber.so")
                .exists()
        );
    }
    let dir = a.dir().to_path_buf();
    drop(a);
    assert!(!dir.exists(), "the unpacked folder outlived its FMU");
}

#[test]
fn an_archive_that_unpacks_past_the_limit_is_refused() {
    let size = std::fs::metadata(fmu("GranularAbsorber")).unwrap().len();
    let e = Fmu::open_limited(fmu("GranularAbsorber"), size / 4)
        .err()
        .expect("opened past the limit")
        .to_string();
    assert!(e.contains("unpacks to more than"), "{e}");
    // A small archive that inflates to 64 MiB of zeros, under a 1 MiB limit.
    let d = scratch("bomb");
    let bomb = d.join("bomb.fmu");
    zip_of(&bomb, &[("resources/zeros.bin", vec![0u8; 64 << 20])]);
    assert!(std::fs::metadata(&bomb).unwrap().len() < 1 << 20);
    let e = Fmu::open_limited(&bomb, 1 << 20).err().unwrap().to_string();
    assert!(e.contains("unpacks to more than 1048576 bytes"), "{e}");
}

#[test]
fn entries_that_leave_the_folder_and_identifiers_that_are_not_names_are_refused() {
    let d = scratch("names");
    let slip = d.join("slip.fmu");
    zip_of(&slip, &[("../../gsa-escaped.txt", b"x".to_vec())]);
    let e = Fmu::open(&slip).err().unwrap().to_string();
    assert!(e.contains("would unpack outside its folder"), "{e}");
    assert!(!std::env::temp_dir().join("gsa-escaped.txt").exists());

    for bad in ["../../../tmp/evil", "a/b", "lib.so", "9lives", ""] {
        let md = model_description().replace(
            "modelIdentifier=\"GranularAbsorber\"",
            &format!("modelIdentifier=\"{bad}\""),
        );
        let p = d.join("bad-id.fmu");
        zip_of(&p, &[("modelDescription.xml", md.into_bytes())]);
        let e = Fmu::open(&p).err().unwrap().to_string();
        assert!(
            e.contains("is not a plain C name") || bad.is_empty(),
            "{bad:?}: {e}"
        );
    }
    for (id, ok) in [
        ("GranularAbsorber", true),
        ("_x1", true),
        ("a-b", false),
        ("é", false),
    ] {
        assert_eq!(valid_model_identifier(id), ok, "{id}");
    }
}
