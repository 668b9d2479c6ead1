//! Files: robot descriptions in TOML and JSON ([`format`](mod@format), feature `serde`, on by
//! default), export to URDF ([`urdf`]) and to MuJoCo's MJCF ([`mjcf`]), and how both turn an
//! actuator into simulator joints ([`joints`]).

#[cfg(feature = "serde")]
pub mod format;
pub mod joints;
pub mod mjcf;
pub mod urdf;

/// Write `bytes` to `path` atomically: a temporary file created exclusively (`create_new`:
/// `O_CREAT | O_EXCL`, which never opens an existing file nor follows a symbolic link) under an
/// unpredictable name (keyed by the standard library's per-process random hasher) in the
/// target's folder, written, flushed to disk, then renamed over `path`; the folder is flushed
/// too. On any failure the temporary is removed and the old file is left as it was. Concurrent
/// writers to one path each write their own temporary and each rename is atomic: the result is
/// one of the complete files. The same protocol as the Python package's writer.
#[cfg(feature = "serde")]
pub(crate) fn atomic_write(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::hash::{BuildHasher, Hasher};
    use std::io::{ErrorKind, Write};
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(ErrorKind::InvalidInput, "the path names no file"))?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let mut tries = 0;
    let (temporary, mut file) = loop {
        let mut key = std::collections::hash_map::RandomState::new().build_hasher();
        key.write_u64(CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed));
        key.write_u32(std::process::id());
        if let Ok(t) = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH) {
            key.write_u128(t.as_nanos());
        }
        let mut file_name = std::ffi::OsString::from(".");
        file_name.push(name);
        file_name.push(format!(".{:016x}.tmp", key.finish()));
        let temporary = folder.join(file_name);
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temporary)
        {
            Ok(file) => break (temporary, file),
            Err(e) if e.kind() == ErrorKind::AlreadyExists && tries < 100 => tries += 1,
            Err(e) => return Err(e),
        }
    };
    let written = (|| {
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temporary, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
        return written;
    }
    #[cfg(unix)]
    if let Ok(dir) = std::fs::File::open(folder) {
        let _ = dir.sync_all();
    }
    Ok(())
}
