//! Packs a model's FMU archive: modelDescription.xml from the variable table, the binary as
//! binaries/linux64/<modelIdentifier>.so, a documentation page and a resources note.

use crate::error::{Error, Result};
use crate::model_description;
use crate::variables::ModelInfo;
use std::io::Write;
use std::path::{Path, PathBuf};

fn io(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

fn zerr(path: &Path, e: zip::result::ZipError) -> Error {
    Error::Parse {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// What `package` wrote.
#[derive(Clone, Debug)]
pub struct PackageReport {
    /// The .fmu file.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: u64,
}

/// Writes `<out_dir>/<identifier>.fmu` around the shared library `so`.
pub fn package(info: &ModelInfo, so: &Path, out_dir: &Path) -> Result<PackageReport> {
    let binary = std::fs::read(so).map_err(|e| io(so, e))?;
    std::fs::create_dir_all(out_dir).map_err(|e| io(out_dir, e))?;
    let path = out_dir.join(format!("{}.fmu", info.identifier));
    // Written aside and renamed, so a reader never sees half an archive.
    let part = out_dir.join(format!(".{}.fmu.part", info.identifier));
    let file = std::fs::File::create(&part).map_err(|e| io(&part, e))?;
    let mut z = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let so_opts = opts.unix_permissions(0o755);
    let resources = format!(
        "{} {} by gsa {}: no resources are needed; the model is in the binary.\n",
        info.identifier,
        info.guid(),
        env!("CARGO_PKG_VERSION")
    );
    let entries = [
        (
            "modelDescription.xml".to_string(),
            model_description::write(info).into_bytes(),
            opts,
        ),
        (
            format!("binaries/linux64/{}.so", info.identifier),
            binary,
            so_opts,
        ),
        (
            "documentation/index.html".into(),
            model_description::documentation(info).into_bytes(),
            opts,
        ),
        ("resources/README.txt".into(), resources.into_bytes(), opts),
    ];
    for (name, data, o) in entries {
        z.start_file(name, o).map_err(|e| zerr(&path, e))?;
        z.write_all(&data).map_err(|e| io(&path, e))?;
    }
    z.finish().map_err(|e| zerr(&path, e))?;
    std::fs::rename(&part, &path).map_err(|e| io(&path, e))?;
    let bytes = std::fs::metadata(&path).map_err(|e| io(&path, e))?.len();
    Ok(PackageReport { path, bytes })
}

/// Writes an SSP archive: `ssd` as SystemStructure.ssd and each FMU under resources/.
pub fn package_ssp(ssd: &str, fmus: &[PathBuf], out: &Path) -> Result<PackageReport> {
    let file = std::fs::File::create(out).map_err(|e| io(out, e))?;
    let mut z = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    z.start_file("SystemStructure.ssd", opts)
        .map_err(|e| zerr(out, e))?;
    z.write_all(ssd.as_bytes()).map_err(|e| io(out, e))?;
    for f in fmus {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let data = std::fs::read(f).map_err(|e| io(f, e))?;
        // Stored: an FMU is already compressed.
        z.start_file(
            format!("resources/{name}"),
            opts.compression_method(zip::CompressionMethod::Stored),
        )
        .map_err(|e| zerr(out, e))?;
        z.write_all(&data).map_err(|e| io(out, e))?;
    }
    z.finish().map_err(|e| zerr(out, e))?;
    let bytes = std::fs::metadata(out).map_err(|e| io(out, e))?.len();
    Ok(PackageReport {
        path: out.to_path_buf(),
        bytes,
    })
}
