//! The registry of problem families: the one place where a family's name is compared.
//!
//! Files (datasets, models) record a family by name and, for datasets, by its settings; reading them back
//! goes through [`Registry::build`], which refuses an unknown name with [`MomError::UnknownFamily`] listing
//! the known ones.

use crate::families::{
    CartpoleFamily, CrocoddylCartpoleFamily, HumanoidReachFamily, HumanoidReachSettings,
    PaperQuadrotorFamily, QuadrotorMazeFamily,
};
use crate::{Dataset, Family, MomError};

/// Builds a family from its recorded settings (`None`: the family's defaults).
pub type FamilyBuilder = fn(Option<&str>) -> Result<Family, MomError>;

/// One registered family.
#[derive(Debug, Clone)]
pub struct FamilyEntry {
    /// The name files record.
    pub name: &'static str,
    /// Other names the command line accepts (`"cartpole"` for `"paper-cartpole"`).
    pub aliases: &'static [&'static str],
    /// One line for listings.
    pub summary: &'static str,
    /// Builds the family from recorded settings.
    pub build: FamilyBuilder,
}

/// The known problem families.
///
/// ```
/// use memory_of_motion::Registry;
/// let r = Registry::builtin();
/// assert_eq!(r.get("cartpole")?.to_string(), "paper-cartpole");
/// let e = r.get("humanoid").unwrap_err().to_string();
/// assert!(e.contains("unknown problem family `humanoid`"), "{e}");
/// # Ok::<(), memory_of_motion::MomError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Registry {
    entries: Vec<FamilyEntry>,
}

fn settings_or_default<T: serde::de::DeserializeOwned + Default>(
    name: &str,
    settings: Option<&str>,
) -> Result<T, MomError> {
    match settings {
        None | Some("") | Some("null") => Ok(T::default()),
        Some(s) => serde_json::from_str(s).map_err(|e| MomError::BadSettings {
            family: name.to_owned(),
            message: e.to_string(),
        }),
    }
}

fn build_cartpole(s: Option<&str>) -> Result<Family, MomError> {
    let f: CartpoleFamily = settings_or_default("paper-cartpole", s)?;
    f.check()?;
    Ok(Family::new(f))
}

fn build_maze(s: Option<&str>) -> Result<Family, MomError> {
    let settings = settings_or_default("quadrotor-maze", s)?;
    Ok(Family::new(QuadrotorMazeFamily::from_settings(settings)?))
}

fn build_quadrotor(s: Option<&str>) -> Result<Family, MomError> {
    let f: PaperQuadrotorFamily = settings_or_default("paper-quadrotor", s)?;
    Ok(Family::new(f))
}

fn build_crocoddyl(s: Option<&str>) -> Result<Family, MomError> {
    let f: CrocoddylCartpoleFamily = settings_or_default("crocoddyl-cartpole", s)?;
    Ok(Family::new(f))
}

fn build_humanoid_reach(s: Option<&str>) -> Result<Family, MomError> {
    let settings: HumanoidReachSettings = settings_or_default("humanoid-reach", s)?;
    Ok(Family::new(HumanoidReachFamily::from_settings(settings)?))
}

impl Registry {
    /// The paper's families: `paper-cartpole`, `quadrotor-maze`, `paper-quadrotor` (no obstacles),
    /// `crocoddyl-cartpole`, and `humanoid-reach` (beyond the paper).
    pub fn builtin() -> Self {
        Self {
            entries: vec![
                FamilyEntry {
                    name: "paper-cartpole",
                    aliases: &["cartpole"],
                    summary: "the paper's cart-pole swing-up (4 states, 1 force, 49 knots)",
                    build: build_cartpole,
                },
                FamilyEntry {
                    name: "quadrotor-maze",
                    aliases: &[],
                    summary: "the paper's quadrotor maze (12 states, 4 rotor forces, RRT-Connect guesses)",
                    build: build_maze,
                },
                FamilyEntry {
                    name: "paper-quadrotor",
                    aliases: &["quadrotor"],
                    summary: "the paper's quadrotor without obstacles (12 states, 4 rotor forces)",
                    build: build_quadrotor,
                },
                FamilyEntry {
                    name: "crocoddyl-cartpole",
                    aliases: &[],
                    summary: "Crocoddyl's cart-pole example (upright at theta = 0, 100 knots)",
                    build: build_crocoddyl,
                },
                FamilyEntry {
                    name: "humanoid-reach",
                    aliases: &[],
                    summary: "the humanoid's kinematic reach behind the bar (10 joints, joint-velocity controls, RRT-Connect guesses)",
                    build: build_humanoid_reach,
                },
            ],
        }
    }

    /// Adds a family (a user's robot); a later entry of the same name replaces the earlier one.
    pub fn register(mut self, entry: FamilyEntry) -> Self {
        self.entries.retain(|e| e.name != entry.name);
        self.entries.push(entry);
        self
    }

    /// The entries, in registration order.
    pub fn entries(&self) -> &[FamilyEntry] {
        &self.entries
    }

    /// The registered names.
    pub fn names(&self) -> Vec<&'static str> {
        self.entries.iter().map(|e| e.name).collect()
    }

    fn entry(&self, name: &str) -> Result<&FamilyEntry, MomError> {
        self.entries
            .iter()
            .find(|e| e.name == name || e.aliases.contains(&name))
            .ok_or_else(|| MomError::UnknownFamily {
                name: name.to_owned(),
                known: self.names().join(", "),
            })
    }

    /// The family `name` (or an alias) with its default settings.
    ///
    /// # Errors
    /// [`MomError::UnknownFamily`].
    pub fn get(&self, name: &str) -> Result<Family, MomError> {
        (self.entry(name)?.build)(None)
    }

    /// The family `name` with recorded settings (JSON; empty or `null` for the defaults).
    ///
    /// # Errors
    /// [`MomError::UnknownFamily`]; [`MomError::BadSettings`] for settings that do not decode.
    pub fn build(&self, name: &str, settings: &str) -> Result<Family, MomError> {
        (self.entry(name)?.build)(Some(settings))
    }

    /// The family that generated `dataset`, with the settings it recorded.
    ///
    /// # Errors
    /// As [`Registry::build`].
    pub fn family_of(&self, dataset: &Dataset) -> Result<Family, MomError> {
        self.build(&dataset.family, &dataset.family_settings)
    }
}

impl Default for Registry {
    fn default() -> Self {
        Self::builtin()
    }
}
