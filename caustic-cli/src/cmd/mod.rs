//! One module per subcommand.

pub mod assign;
pub mod bench;
pub mod blend;
pub mod refine;
pub mod render;
pub mod sample;
pub mod target;
pub mod tps;

use std::path::{Path, PathBuf};

use crate::error::{CliError, CliResult};

/// The most frames `blend` and `render` write in one run. Every frame is held in memory
/// until the run ends (one exposure serves them all), so the count is bounded.
pub const MAX_FRAMES: usize = 1000;

/// The most pixels `blend` and `render` hold over all frames of one run (frames × width ×
/// height), 2²⁷: e.g. 8 frames of 4096×4096, or one of 11585×11585 (the renderer holds
/// about 50 bytes a pixel while it renders, so this stays within ~7 GB).
pub const MAX_FRAME_PIXELS: usize = 1 << 27;

/// Refuse a frame count or total size the run could not hold in memory.
pub(crate) fn check_frames(
    frames: usize,
    width: usize,
    height: usize,
    flag: &str,
) -> CliResult<()> {
    if frames > MAX_FRAMES {
        return Err(CliError::msg(format!(
            "{flag}: {frames} frames are too many: at most {MAX_FRAMES} (all are held in memory)"
        )));
    }
    let pixels = (frames as u128) * (width as u128) * (height as u128);
    if pixels > MAX_FRAME_PIXELS as u128 {
        return Err(CliError::msg(format!(
            "{frames} frame{} of {width}x{height} are {pixels} pixels: at most {MAX_FRAME_PIXELS} (2^27) \
             are held in memory (use fewer frames or a smaller --size)",
            if frames == 1 { "" } else { "s" }
        )));
    }
    Ok(())
}

/// Print the `--json` object on standard output. A write that fails (a closed pipe, a full
/// disk) is an error of its own, not a panic.
pub(crate) fn print_json(v: &serde_json::Value) -> CliResult<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{v}")
        .and_then(|()| out.flush())
        .map_err(|e| CliError::msg(format!("standard output: cannot write the JSON: {e}")))
}

/// The output folder of `blend`, `render` and `demo`, written all or nothing.
///
/// Every file of a run goes into a fresh hidden folder inside `DIR` (so that moving a file
/// out of it is a rename on one filesystem, whatever `DIR` is mounted on); only when all of
/// them are written does [`Staging::commit`] move them into `DIR` and delete the files an
/// earlier run left there under this command's names (`frame_NNN.EXT` for the command's
/// extensions, and `animation.gif`), so `DIR` never mixes two runs of one command, and the
/// staging folders of killed runs (on Linux, where a dead process id can be told). Nothing
/// else in `DIR` is touched. When the run fails (or the value is dropped uncommitted) the
/// hidden folder is removed, and `DIR` too if this run created it.
pub(crate) struct Staging {
    dir: PathBuf,
    tmp: PathBuf,
    /// The folders this run created on the way to `dir` (`dir` first).
    created: Vec<PathBuf>,
    committed: bool,
}

impl Staging {
    /// A fresh staging folder in `dir` (created if missing; it must not be a file). Call it
    /// before the work, so that an output folder that cannot be written is reported at once.
    pub(crate) fn new(dir: &Path) -> CliResult<Staging> {
        if dir.exists() && !dir.is_dir() {
            return Err(CliError::file(dir, "exists and is not a directory"));
        }
        let created = create_dirs(dir)?;
        let pid = std::process::id();
        for k in 0u32..100 {
            let tmp = dir.join(format!(".caustic-partial-{pid}-{k}"));
            match std::fs::create_dir(&tmp) {
                Ok(()) => {
                    return Ok(Staging {
                        dir: dir.to_path_buf(),
                        tmp,
                        created,
                        committed: false,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => {
                    remove_created(&created);
                    return Err(CliError::file(dir, format!("cannot write into it: {e}")));
                }
            }
        }
        remove_created(&created);
        Err(CliError::file(
            dir,
            "cannot write into it: 100 staging folders of this process exist already",
        ))
    }

    /// The staging folder (write the run's files here).
    pub(crate) fn path(&self) -> &Path {
        &self.tmp
    }

    /// Where a staged file will end up.
    pub(crate) fn final_path(&self, staged: &Path) -> PathBuf {
        match staged.file_name() {
            Some(n) => self.dir.join(n),
            None => self.dir.clone(),
        }
    }

    /// Move every staged file into the output folder, then remove this command's stale
    /// outputs (`frame_NNN.EXT` with EXT in `exts`, `animation.gif`) that this run did not
    /// write.
    pub(crate) fn commit(mut self, exts: &[&str]) -> CliResult<()> {
        let staged: Vec<PathBuf> = std::fs::read_dir(&self.tmp)
            .and_then(|it| it.map(|e| e.map(|e| e.path())).collect())
            .map_err(|e| {
                CliError::file(&self.dir, format!("cannot list the written files: {e}"))
            })?;
        // check every destination before moving anything, so a blocked one moves none
        for s in &staged {
            let dest = self.final_path(s);
            if let Ok(meta) = std::fs::symlink_metadata(&dest)
                && meta.is_dir()
            {
                return Err(CliError::file(
                    &dest,
                    "is a directory, so this output cannot be written there",
                ));
            }
        }
        for s in &staged {
            let dest = self.final_path(s);
            std::fs::rename(s, &dest)
                .map_err(|e| CliError::file(&dest, format!("cannot write: {e}")))?;
        }
        self.committed = true;
        let _ = std::fs::remove_dir(&self.tmp);
        let written: Vec<PathBuf> = staged.iter().map(|s| self.final_path(s)).collect();
        let entries = std::fs::read_dir(&self.dir)
            .map_err(|e| CliError::file(&self.dir, format!("cannot list: {e}")))?;
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name();
            if entry.file_type().is_ok_and(|t| t.is_dir())
                && abandoned_staging(&name.to_string_lossy())
            {
                // a killed run's staging folder: nothing in it was ever an output
                let _ = std::fs::remove_dir_all(&path);
                continue;
            }
            let is_file = entry.file_type().is_ok_and(|t| t.is_file());
            if is_file && is_output_name(&name.to_string_lossy(), exts) && !written.contains(&path)
            {
                std::fs::remove_file(&path).map_err(|e| {
                    CliError::file(
                        &path,
                        format!("cannot remove this output of an earlier run: {e}"),
                    )
                })?;
            }
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
            remove_created(&self.created);
        }
    }
}

/// Create `dir` and any missing folder above it; returns the folders created, deepest first,
/// for [`remove_created`] to take back when the run fails.
pub(crate) fn create_dirs(dir: &Path) -> CliResult<Vec<PathBuf>> {
    let mut missing = Vec::new();
    let mut at = Some(dir);
    while let Some(d) = at {
        if d.as_os_str().is_empty() || d.exists() {
            break;
        }
        missing.push(d.to_path_buf());
        at = d.parent();
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::file(dir, format!("cannot create the directory: {e}")))?;
    Ok(missing)
}

/// Remove the folders [`create_dirs`] made, deepest first, each only if it is empty: nothing
/// of anyone else's is ever removed.
pub(crate) fn remove_created(created: &[PathBuf]) {
    for d in created {
        if std::fs::remove_dir(d).is_err() {
            break;
        }
    }
}

/// A staging folder name (`.caustic-partial-PID-K`) of a process that no longer runs. Only
/// where that can be told (Linux, by `/proc/PID`); elsewhere none is taken for abandoned.
fn abandoned_staging(name: &str) -> bool {
    let Some(rest) = name.strip_prefix(".caustic-partial-") else {
        return false;
    };
    let Some((pid, k)) = rest.split_once('-') else {
        return false;
    };
    let (Ok(pid), Ok(_)) = (pid.parse::<u32>(), k.parse::<u32>()) else {
        return false;
    };
    cfg!(target_os = "linux")
        && pid != std::process::id()
        && Path::new("/proc/self").exists()
        && !Path::new("/proc").join(pid.to_string()).exists()
}

/// `animation.gif`, or `frame_` + exactly three digits + `.EXT` with EXT in `exts`: the
/// names `blend` and `render` write (at most [`MAX_FRAMES`] = 1000 frames, `frame_000` to
/// `frame_999`), and no others, so a user's `frame_0001.png` is never taken for ours.
pub(crate) fn is_output_name(name: &str, exts: &[&str]) -> bool {
    if name == "animation.gif" {
        return true;
    }
    let Some(rest) = name.strip_prefix("frame_") else {
        return false;
    };
    let Some((digits, ext)) = rest.split_once('.') else {
        return false;
    };
    digits.len() == 3 && digits.bytes().all(|b| b.is_ascii_digit()) && exts.contains(&ext)
}

#[cfg(test)]
mod tests {
    use super::is_output_name;

    #[test]
    fn output_names() {
        let e = ["png", "npy"];
        assert!(is_output_name("frame_000.png", &e));
        assert!(is_output_name("frame_999.npy", &e));
        assert!(!is_output_name("frame_1000.npy", &e));
        assert!(!is_output_name("frame_0001.png", &e));
        assert!(is_output_name("animation.gif", &e));
        assert!(!is_output_name("frame_000.exr", &e));
        assert!(!is_output_name("frame_00.png", &e));
        assert!(!is_output_name("frame_abc.png", &e));
        assert!(!is_output_name("frame_000.png.bak", &e));
        assert!(!is_output_name("notes.txt", &e));
    }
}
