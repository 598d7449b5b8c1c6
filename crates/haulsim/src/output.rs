//! Atomic results: a command's outputs appear together or not at all.
//!
//! [`OutputDir`] stages every file of a command in a hidden directory
//! `.haulsim-staging-<name>-<pid>` next to the output directory (in its parent, so that the
//! final step is a rename on one file system). [`OutputDir::commit`] writes `manifest.json`
//! last — the list of every file the command wrote, with its size — and then swaps the
//! staging directory in place of the output directory:
//!
//! - on Linux with one atomic `renameat2(RENAME_EXCHANGE)`: at every instant the output
//!   directory is either the previous complete result or the new complete result;
//! - elsewhere (or where the file system cannot exchange) with two renames, old output ->
//!   `.haulsim-old-<name>-<pid>`, staging -> output; a crash between the two leaves the
//!   previous result in the `-old-` directory, which the next command moves back.
//!
//! The previous result is deleted only after the swap. The guarantee is against crashes and
//! kills of the process (the file system has every byte written before the swap); files
//! are not `fsync`ed (that would cost about 0.1 s per 100 MB), so after a power loss the
//! file system's own ordering decides what survives. Since the whole directory is
//! replaced, no file of an earlier command survives next to the new ones: the directory
//! holds exactly the files its manifest lists. A failed command removes its staging
//! directory and leaves the previous result untouched; staging and old directories of
//! processes that died (killed, power loss) are removed by the next command that writes
//! into the same parent directory.
//!
//! An existing output directory is only replaced when it is empty or a haulsim result
//! (it has a `manifest.json`, or holds only file names haulsim writes); anything else is an
//! input error, so `--out ~/Documents` cannot delete a user's files.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// `text` (an error message) with the staging directories of this process shown as the
/// output directories they stand for: `.../.haulsim-staging-out-<pid>/loads.csv` becomes
/// `.../out/loads.csv`, the file the user asked for (a failed command leaves it as it was).
pub fn unstage(text: &str) -> String {
    unstage_pid(text, std::process::id())
}

fn unstage_pid(text: &str, pid: u32) -> String {
    let tail = format!("-{pid}");
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(STAGING_PREFIX) {
        out.push_str(&rest[..at]);
        let after = &rest[at + STAGING_PREFIX.len()..];
        // The directory name ends at the next path separator (or at the end of a word).
        let end = after
            .find(|c: char| c == '/' || c == '\\' || c.is_whitespace() || c == ':')
            .unwrap_or(after.len());
        match after[..end].strip_suffix(&tail) {
            Some(name) if !name.is_empty() => out.push_str(name),
            _ => out.push_str(&rest[at..at + STAGING_PREFIX.len() + end]),
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// Name of the manifest file in every output directory.
pub const MANIFEST: &str = "manifest.json";

const STAGING_PREFIX: &str = ".haulsim-staging-";
const OLD_PREFIX: &str = ".haulsim-old-";

/// File names haulsim writes (a directory holding only these is a haulsim result, also
/// from versions without a manifest).
const KNOWN_FILES: [&str; 21] = [
    "scenario.toml",
    "road.csv",
    "wheel_inputs.csv",
    "road.png",
    "loads.csv",
    "loads.png",
    "psd.csv",
    "psd.png",
    "damage.csv",
    "life.png",
    "summary.json",
    "study.csv",
    "study.png",
    "study.svg",
    "study_summary.csv",
    "study_trends.csv",
    "shard.json",
    "report.html",
    MANIFEST,
    "cycles.csv",
    "cycles.csv.json",
];

/// One file of a result.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManifestEntry {
    /// File name inside the output directory.
    pub name: String,
    /// Size [bytes].
    pub bytes: u64,
}

/// `manifest.json`: what one command wrote into its output directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// The command (`run`, `road`, ...).
    pub command: String,
    /// haulsim version that wrote it.
    pub haulsim_version: String,
    /// Every file of the result except the manifest itself, sorted by name.
    pub files: Vec<ManifestEntry>,
}

impl Manifest {
    /// Reads the manifest of an output directory, `None` when there is none or it cannot
    /// be read.
    pub fn read(dir: &Path) -> Option<Manifest> {
        let text = fs::read_to_string(dir.join(MANIFEST)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Whether the directory holds exactly the listed files with the listed sizes (plus
    /// the manifest).
    pub fn matches(&self, dir: &Path) -> bool {
        let Ok(entries) = fs::read_dir(dir) else {
            return false;
        };
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n != MANIFEST)
            .collect();
        names.sort();
        let listed: Vec<&str> = self.files.iter().map(|f| f.name.as_str()).collect();
        names == listed
            && self
                .files
                .iter()
                .all(|f| fs::metadata(dir.join(&f.name)).is_ok_and(|m| m.len() == f.bytes))
    }
}

/// A set of output files committed atomically as one directory (see the [module
/// docs](self)).
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    command: String,
    committed: bool,
}

impl OutputDir {
    /// Prepares to write the result of `command` into `target`: checks that `target` is a
    /// directory (or absent), removes stale staging directories of dead processes next to
    /// it and creates this process's staging directory.
    pub fn create(target: &Path, command: &str) -> Result<OutputDir> {
        let name = target
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| *n != "." && *n != "..")
            .map(str::to_string);
        let target_abs = absolute(target)?;
        let name = match name {
            Some(n) => n,
            None => target_abs
                .file_name()
                .and_then(|n| n.to_str())
                .map(str::to_string)
                .ok_or_else(|| Error::OutputPath {
                    path: target.to_path_buf(),
                    message: "cannot be used as an output directory".into(),
                })?,
        };
        let parent =
            target_abs
                .parent()
                .map(Path::to_path_buf)
                .ok_or_else(|| Error::OutputPath {
                    path: target.to_path_buf(),
                    message: "cannot be used as an output directory (no parent)".into(),
                })?;
        match fs::metadata(&target_abs) {
            Ok(m) if !m.is_dir() => {
                return Err(Error::OutputPath {
                    path: target.to_path_buf(),
                    message: "is not a directory (it names an existing file); choose another --out"
                        .into(),
                });
            }
            Ok(_) => check_replaceable(&target_abs, target)?,
            Err(_) => {}
        }
        if !parent.as_os_str().is_empty() {
            fs::create_dir_all(&parent).map_err(|e| Error::write(&parent, e))?;
        }
        clean_stale(&parent, &name);
        let staging = parent.join(format!("{STAGING_PREFIX}{name}-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(|e| Error::write(&staging, e))?;
        }
        fs::create_dir(&staging).map_err(|e| Error::write(&staging, e))?;
        Ok(OutputDir {
            target: target_abs,
            staging,
            command: command.to_string(),
            committed: false,
        })
    }

    /// The final directory.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Staging path of a file to be written under `name`.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes a whole file into the staging directory.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let p = self.path(name);
        let mut f = fs::File::create(&p).map_err(|e| Error::write(&p, e))?;
        f.write_all(bytes).map_err(|e| Error::write(&p, e))
    }

    /// Writes `manifest.json` (last), then swaps the staging directory in place of the
    /// target. Returns the final paths of the files, manifest last.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        for e in fs::read_dir(&self.staging).map_err(|e| Error::write(&self.staging, e))? {
            let e = e.map_err(|e| Error::write(&self.staging, e))?;
            let name = e.file_name().to_string_lossy().into_owned();
            if name == MANIFEST {
                continue;
            }
            let bytes = e
                .metadata()
                .map_err(|err| Error::write(e.path(), err))?
                .len();
            files.push(ManifestEntry { name, bytes });
        }
        files.sort_by(|a, b| a.name.cmp(&b.name));
        let manifest = Manifest {
            command: self.command.clone(),
            haulsim_version: env!("CARGO_PKG_VERSION").to_string(),
            files,
        };
        let text = serde_json::to_string_pretty(&manifest)
            .map_err(|e| Error::internal_from("manifest", e))?;
        self.write(MANIFEST, format!("{text}\n").as_bytes())?;
        swap_in(&self.staging, &self.target)?;
        self.committed = true;
        let mut out: Vec<PathBuf> = manifest
            .files
            .iter()
            .map(|f| self.target.join(&f.name))
            .collect();
        out.push(self.target.join(MANIFEST));
        Ok(out)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// Writes one file atomically: into a temporary next to it, then renamed over it.
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if path.is_dir() {
        return Err(Error::OutputPath {
            path: path.to_path_buf(),
            message: "is a directory, expected a file name".into(),
        });
    }
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| Error::OutputPath {
            path: path.to_path_buf(),
            message: "is not a file name".into(),
        })?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match fs::metadata(dir) {
        Ok(m) if !m.is_dir() => {
            return Err(Error::OutputPath {
                path: dir.to_path_buf(),
                message: "is not a directory".into(),
            });
        }
        Ok(_) => {}
        Err(_) => fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?,
    }
    let tmp = dir.join(format!(".{name}.haulsim-tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp).map_err(|e| Error::write(&tmp, e))?;
        f.write_all(bytes).map_err(|e| Error::write(&tmp, e))?;
        drop(f);
        fs::rename(&tmp, path).map_err(|e| Error::write(path, e))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::path::absolute(p).map_err(|e| Error::OutputPath {
        path: p.to_path_buf(),
        message: format!("cannot be resolved: {e}"),
    })
}

/// An existing directory may be replaced when it is empty or a haulsim result.
fn check_replaceable(dir: &Path, shown: &Path) -> Result<()> {
    if dir.join(MANIFEST).is_file() {
        return Ok(());
    }
    let entries = fs::read_dir(dir).map_err(|e| Error::read(dir, e))?;
    let foreign: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !KNOWN_FILES.contains(&n.as_str()) && !n.starts_with(".haulsim-"))
        .take(3)
        .collect();
    if foreign.is_empty() {
        Ok(())
    } else {
        Err(Error::OutputPath {
            path: shown.to_path_buf(),
            message: format!(
                "exists and is not a haulsim output directory (it has {}{}, and no manifest.json); the whole directory would be replaced: choose another --out",
                foreign.join(", "),
                if foreign.len() == 3 { ", ..." } else { "" }
            ),
        })
    }
}

fn pid_of(entry: &str, prefix: &str) -> Option<(String, u32)> {
    let rest = entry.strip_prefix(prefix)?;
    let (name, pid) = rest.rsplit_once('-')?;
    Some((name.to_string(), pid.parse().ok()?))
}

/// Whether a process with this id is alive.
fn alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    #[cfg(unix)]
    {
        let Ok(p) = libc::pid_t::try_from(pid) else {
            return false;
        };
        // SAFETY: kill with signal 0 only checks for the process; it sends nothing.
        let r = unsafe { libc::kill(p, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
    }
    #[cfg(not(unix))]
    {
        true
    }
}

/// Removes staging directories of dead processes in `parent`; moves back a previous result
/// left in an `-old-` directory by a crash between the two renames of the fallback swap.
fn clean_stale(parent: &Path, _name: &str) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for e in entries.filter_map(|e| e.ok()) {
        let entry = e.file_name().to_string_lossy().into_owned();
        if let Some((_, pid)) = pid_of(&entry, STAGING_PREFIX) {
            if !alive(pid) {
                let _ = fs::remove_dir_all(e.path());
            }
        } else if let Some((name, pid)) = pid_of(&entry, OLD_PREFIX)
            && !alive(pid)
        {
            let target = parent.join(&name);
            if target.exists() {
                let _ = fs::remove_dir_all(e.path());
            } else {
                let _ = fs::rename(e.path(), &target);
            }
        }
    }
}

/// Puts `staging` in place of `target` and deletes what `target` held before.
fn swap_in(staging: &Path, target: &Path) -> Result<()> {
    if !target.exists() {
        return fs::rename(staging, target).map_err(|e| Error::write(target, e));
    }
    #[cfg(target_os = "linux")]
    {
        if exchange(staging, target).is_ok() {
            // `staging` now holds the previous result.
            let _ = fs::remove_dir_all(staging);
            return Ok(());
        }
    }
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let parent = target.parent().unwrap_or(Path::new("."));
    let old = parent.join(format!("{OLD_PREFIX}{name}-{}", std::process::id()));
    if old.exists() {
        fs::remove_dir_all(&old).map_err(|e| Error::write(&old, e))?;
    }
    fs::rename(target, &old).map_err(|e| Error::write(target, e))?;
    if let Err(e) = fs::rename(staging, target) {
        let _ = fs::rename(&old, target);
        return Err(Error::write(target, e));
    }
    let _ = fs::remove_dir_all(&old);
    Ok(())
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let ca = CString::new(a.as_os_str().as_bytes())?;
    let cb = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both paths are valid NUL-terminated strings; renameat2 only reads them.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("haulsim-out-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn unstage_shows_the_output_directory() {
        assert_eq!(
            unstage_pid(
                "/a/.haulsim-staging-out-77/loads.csv: cannot write: full",
                77
            ),
            "/a/out/loads.csv: cannot write: full"
        );
        assert_eq!(
            unstage_pid(
                "x .haulsim-staging-my-run-2-77/a.csv and .haulsim-staging-b-77",
                77
            ),
            "x my-run-2/a.csv and b"
        );
        // Another process's directory, or no pid: unchanged.
        for t in [
            "/a/.haulsim-staging-out-78/l.csv",
            "/a/.haulsim-staging-out/l.csv",
        ] {
            assert_eq!(unstage_pid(t, 77), t);
        }
        assert_eq!(unstage_pid("plain text", 77), "plain text");
    }

    #[test]
    fn uncommitted_set_leaves_nothing_and_commit_replaces_the_whole_directory() {
        let base = tmp("a");
        let out = base.join("o");
        {
            let o = OutputDir::create(&out, "t").unwrap();
            o.write("a.csv", b"x\n").unwrap();
        }
        assert!(!out.exists(), "failed run must leave no directory");
        assert_eq!(fs::read_dir(&base).unwrap().count(), 0, "no staging left");
        let o = OutputDir::create(&out, "t").unwrap();
        o.write("a.csv", b"x\n").unwrap();
        o.write("b.csv", b"yy\n").unwrap();
        o.commit().unwrap();
        let m = Manifest::read(&out).unwrap();
        assert!(m.matches(&out));
        assert_eq!(m.files.len(), 2);
        // A second command replaces everything: b.csv of the first does not survive.
        let o = OutputDir::create(&out, "t2").unwrap();
        o.write("a.csv", b"z\n").unwrap();
        o.commit().unwrap();
        assert!(!out.join("b.csv").exists());
        assert_eq!(fs::read(out.join("a.csv")).unwrap(), b"z\n");
        assert!(Manifest::read(&out).unwrap().matches(&out));
        assert_eq!(fs::read_dir(&base).unwrap().count(), 1, "only the result");
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn refuses_files_and_foreign_directories_and_cleans_stale_staging() {
        let base = tmp("b");
        fs::write(base.join("f"), b"x").unwrap();
        let e = OutputDir::create(&base.join("f"), "t").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("is not a directory"), "{e}");
        fs::create_dir(base.join("docs")).unwrap();
        fs::write(base.join("docs/thesis.tex"), b"x").unwrap();
        let e = OutputDir::create(&base.join("docs"), "t").unwrap_err();
        assert!(e.to_string().contains("not a haulsim output"), "{e}");
        // A stale staging directory of a dead process (pid far above pid_max) is removed.
        let stale = base.join(".haulsim-staging-o-999999999");
        fs::create_dir(&stale).unwrap();
        let o = OutputDir::create(&base.join("o"), "t").unwrap();
        assert!(!stale.exists());
        drop(o);
        fs::remove_dir_all(&base).unwrap();
    }
}
