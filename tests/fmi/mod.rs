//! The FMUs as users get them: packed by `gsa fmu build`, loaded through the library's FMI
//! host, and driven by fmpy. The first test to need them builds them (cargo-zigbuild from a
//! Python venv, which is made on demand when GSA_VENV does not name one).

mod boundary;
mod fmpy;
mod package;
mod host;
mod states;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Python venv with fmpy, ziglang and cargo-zigbuild.
pub fn venv() -> &'static Path {
    static V: OnceLock<PathBuf> = OnceLock::new();
    V.get_or_init(|| {
        let dir = std::env::var_os("GSA_VENV")
            .map(PathBuf::from)
            .unwrap_or_else(|| Path::new(env!("CARGO_TARGET_TMPDIR")).join("venv"));
        let py = dir.join("bin/python");
        let ready = py.exists()
            && Command::new(&py)
                .args(["-c", "import fmpy, ziglang, zenoh, openseespy.opensees, meshio"])
                .status()
                .is_ok_and(|s| s.success());
        if !ready {
            let made = Command::new("python3")
                .arg("-m")
                .arg("venv")
                .arg(&dir)
                .status();
            assert!(
                made.is_ok_and(|s| s.success()),
                "python3 -m venv {} failed",
                dir.display()
            );
            let pip = Command::new(&py)
                .args(["-m", "pip", "install", "-q", "-r"])
                .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/requirements.txt"))
                .status();
            assert!(
                pip.is_ok_and(|s| s.success()),
                "pip install into {} failed",
                dir.display()
            );
        }
        dir
    })
}

/// PATH with the venv first (cargo-zigbuild, zig).
pub fn path_env() -> std::ffi::OsString {
    let mut p = venv().join("bin").into_os_string();
    p.push(":");
    p.push(std::env::var_os("PATH").unwrap_or_default());
    p
}

/// Whether this is the fast tier (GSA_FAST set by .ci/fast): no Python, FMUs built natively.
pub fn fast() -> bool {
    std::env::var_os("GSA_FAST").is_some()
}

/// The folder with GranularAbsorber.fmu and ShearBuilding.fmu, built once per test run.
pub fn fmus() -> &'static Path {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        // A child test process (see the memory test) uses its parent's build.
        if let Some(d) = std::env::var_os("GSA_FMUS_DIR") {
            return PathBuf::from(d);
        }
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmus");
        let mut build = Command::new(env!("CARGO_BIN_EXE_gsa"));
        build.args(["fmu", "build", "--out"]).arg(&out);
        if fast() {
            // The fast tier (.ci/fast): plain cargo for this machine's glibc, no venv.
            build.arg("--native");
        } else {
            build.env("PATH", path_env());
        }
        let st = build.status().expect("running gsa fmu build");
        assert!(st.success(), "gsa fmu build failed");
        out
    })
}

/// Path of one packed FMU.
pub fn fmu(name: &str) -> PathBuf {
    fmus().join(format!("{name}.fmu"))
}

/// Runs a Python script of tests/python with the venv's Python; returns stdout.
pub fn python(script: &str, args: &[&str]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/python")
        .join(script);
    let out = Command::new(venv().join("bin/python"))
        .arg(&path)
        .args(args)
        .output()
        .expect("running python");
    assert!(
        out.status.success(),
        "{script} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}
