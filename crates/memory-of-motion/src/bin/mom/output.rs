//! Outputs checked before the work and written as a unit.
//!
//! [`check_output_file`] makes sure a file can be created where the user asked (its folder exists or can be
//! made, is writable, and no folder stands at the path) before any solving or clustering starts.
//! [`Staging`] writes a set of outputs into a hidden folder beside their targets and renames them into
//! place only once all of them are written: a failure leaves the previous state, never a mix, and error
//! messages name the user's paths, not the temporary ones.

use std::path::{Path, PathBuf};

use memory_of_motion::MomError;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> MomError + '_ {
    move |source| MomError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Creates `dir` (and its parents) if needed and checks that files can be created in it.
///
/// # Errors
/// [`MomError::Io`] or [`MomError::InvalidInput`] naming `dir`.
pub fn check_output_dir(dir: &Path) -> Result<(), MomError> {
    if dir.exists() && !dir.is_dir() {
        return Err(MomError::InvalidInput(format!(
            "{}: not a folder (a file stands where the output folder must be)",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let probe = dir.join(format!(".mom-probe-{}", std::process::id()));
    std::fs::File::create(&probe).map_err(io(dir))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks that the file `path` can be written: no folder stands at it, and its folder exists or can be
/// made and is writable.
///
/// # Errors
/// [`MomError::Io`] or [`MomError::InvalidInput`] naming the path or its folder.
pub fn check_output_file(path: &Path) -> Result<(), MomError> {
    if path.is_dir() {
        return Err(MomError::InvalidInput(format!(
            "{}: is a folder, expected a file name",
            path.display()
        )));
    }
    if path.file_name().is_none() {
        return Err(MomError::InvalidInput(format!(
            "{}: expected a file name",
            path.display()
        )));
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_output_dir(dir)
}

/// A set of files written under temporary names in a hidden folder of `dir`, moved into `dir` together by
/// [`Staging::commit`]; dropped uncommitted, the hidden folder and its files are removed.
pub struct Staging {
    dir: PathBuf,
    stage: PathBuf,
    names: Vec<String>,
    committed: bool,
}

impl Staging {
    /// Checks `dir` ([`check_output_dir`]) and makes the hidden folder.
    ///
    /// # Errors
    /// [`MomError::Io`] or [`MomError::InvalidInput`] naming `dir`.
    pub fn new(dir: &Path) -> Result<Self, MomError> {
        check_output_dir(dir)?;
        let stage = dir.join(format!(".mom-staging-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&stage);
        std::fs::create_dir(&stage).map_err(io(dir))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            stage,
            names: Vec::new(),
            committed: false,
        })
    }

    /// The temporary path of the output `name`, recorded for [`Staging::commit`].
    pub fn path(&mut self, name: &str) -> PathBuf {
        self.names.push(name.to_owned());
        self.stage.join(name)
    }

    /// The temporary path of the output `name`, not recorded.
    pub fn temp(&self, name: &str) -> PathBuf {
        self.stage.join(name)
    }

    /// The final path of the output `name`.
    pub fn target(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// `e` with the temporary folder's path replaced by the target folder's, so messages name the user's
    /// paths.
    pub fn fix(&self, e: MomError) -> MomError {
        let text = e.to_string();
        let stage = self.stage.display().to_string();
        if text.contains(&stage) {
            MomError::InvalidInput(text.replace(&stage, &self.dir.display().to_string()))
        } else {
            e
        }
    }

    /// Runs `f`, fixing the paths in its error.
    ///
    /// # Errors
    /// `f`'s, with [`Staging::fix`].
    pub fn run<T>(&self, f: impl FnOnce() -> Result<T, MomError>) -> Result<T, MomError> {
        f().map_err(|e| self.fix(e))
    }

    /// Moves every recorded output into place.
    ///
    /// # Errors
    /// [`MomError::Io`] naming the target that could not be replaced.
    pub fn commit(mut self) -> Result<(), MomError> {
        for name in &self.names {
            let target = self.dir.join(name);
            std::fs::rename(self.stage.join(name), &target).map_err(io(&target))?;
        }
        self.committed = true;
        let _ = std::fs::remove_dir_all(&self.stage);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}
