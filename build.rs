//! Compiles the FMI host's C logger shim when the `host` feature is on.
fn main() {
    println!("cargo:rerun-if-changed=src/host/logger.c");
    #[cfg(feature = "host")]
    cc::Build::new()
        .file("src/host/logger.c")
        .warnings(true)
        .compile("gsa_host_logger");
}
