//! `cargo xtask <experiment>`: the paper's experiments, each writing `results/<name>/`.
//!
//! One file per experiment; `main` only dispatches. Run `cargo xtask help` for the list.

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};

mod cartpole;
mod humanoid;
mod humanoid_warmstart;
mod plots;
mod quadrotor;
mod scalability;
mod toy;
mod warmstart;

/// The experiments this binary knows, with a one-line description each.
const EXPERIMENTS: &[(&str, &str)] = &[
    (
        "toy",
        "the toy example: touching vs crossing sine pairs (results/toy)",
    ),
    (
        "cartpole",
        "cart-pole swing-up: generate, cluster in SO(2), plots [--full] (results/cartpole)",
    ),
    (
        "scalability",
        "filtration time against N and T [--full] (results/scalability)",
    ),
    (
        "quadrotor",
        "quadrotor maze: dataset, six topological classes, pictures [--full] (results/quadrotor)",
    ),
    (
        "humanoid",
        "humanoid reaching: joint space vs interaction mesh, above/below the bar (results/humanoid)",
    ),
    (
        "humanoid-warmstart",
        "warm-start benchmark on the humanoid's kinematic reach: cold, MLP, KNN, MoE (results/humanoid_warmstart)",
    ),
    (
        "warmstart",
        "warm-start benchmark on the maze: mixture of experts vs MLP, KNN, cold start (results/warmstart)",
    ),
];

/// `--name value` and `--flag` options of an experiment.
pub struct Flags {
    values: BTreeMap<String, Option<String>>,
}

impl Flags {
    fn parse(args: &[String]) -> Result<Self> {
        let mut values = BTreeMap::new();
        let mut it = args.iter().peekable();
        while let Some(a) = it.next() {
            let Some(name) = a.strip_prefix("--") else {
                bail!("unexpected argument `{a}` (options are --name [value])");
            };
            if let Some((k, v)) = name.split_once('=') {
                values.insert(k.to_owned(), Some(v.to_owned()));
            } else if it.peek().is_some_and(|n| !n.starts_with("--")) {
                values.insert(name.to_owned(), it.next().cloned());
            } else {
                values.insert(name.to_owned(), None);
            }
        }
        Ok(Self { values })
    }

    /// Whether `--name` was given.
    pub fn flag(&self, name: &str) -> bool {
        self.values.contains_key(name)
    }

    fn parsed<T: std::str::FromStr>(&self, name: &str) -> Result<Option<T>> {
        match self.values.get(name) {
            None => Ok(None),
            Some(None) => bail!("--{name} needs a value"),
            Some(Some(v)) => v
                .parse()
                .map(Some)
                .map_err(|_| anyhow::anyhow!("--{name} `{v}` is not valid")),
        }
    }

    /// Refuses options outside `known` (names without the leading `--`), listing the known ones.
    pub fn allow_only(&self, known: &[&str]) -> Result<()> {
        if let Some(bad) = self.values.keys().find(|k| !known.contains(&k.as_str())) {
            let list: Vec<String> = known.iter().map(|k| format!("--{k}")).collect();
            bail!("unknown option `--{bad}` (options: {})", list.join(", "));
        }
        Ok(())
    }

    /// `--name PATH`, or `None`.
    pub fn path(&self, name: &str) -> Result<Option<PathBuf>> {
        Ok(self.parsed::<String>(name)?.map(PathBuf::from))
    }

    /// `--name N` as an unsigned 64-bit integer, or `default`.
    pub fn u64_or(&self, name: &str, default: u64) -> Result<u64> {
        Ok(self.parsed(name)?.unwrap_or(default))
    }

    /// `--name N`, or `default`.
    pub fn usize_or(&self, name: &str, default: usize) -> Result<usize> {
        Ok(self.parsed(name)?.unwrap_or(default))
    }

    /// `--name X`, or `default`.
    pub fn f64_or(&self, name: &str, default: f64) -> Result<f64> {
        Ok(self.parsed(name)?.unwrap_or(default))
    }

    /// `--name a,b,c` as numbers, or `None`.
    pub fn f64_list(&self, name: &str) -> Result<Option<Vec<f64>>> {
        let Some(s) = self.parsed::<String>(name)? else {
            return Ok(None);
        };
        s.split(',')
            .map(|t| {
                t.trim()
                    .parse()
                    .with_context(|| format!("--{name}: `{t}` is not a number"))
            })
            .collect::<Result<Vec<f64>>>()
            .map(Some)
    }

    /// `--name a,b,c` as indices, or `None`.
    pub fn usize_list(&self, name: &str) -> Result<Option<Vec<usize>>> {
        Ok(self
            .f64_list(name)?
            .map(|v| v.into_iter().map(|x| x as usize).collect()))
    }

    /// `--threads N`, default: the available parallelism.
    pub fn threads(&self) -> Result<usize> {
        let n = std::thread::available_parallelism().map_or(1, usize::from);
        self.usize_or("threads", n)
    }

    /// `--out DIR`, default `results/<name>` under the workspace root; created.
    pub fn out_dir(&self, name: &str) -> Result<PathBuf> {
        let dir = match self.parsed::<String>("out")? {
            Some(d) => PathBuf::from(d),
            None => workspace_root().join("results").join(name),
        };
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(dir)
    }
}

/// The workspace root (the parent of `xtask/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Writes pretty JSON.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let s = serde_json::to_string_pretty(value)?;
    std::fs::write(path, s + "\n").with_context(|| format!("writing {}", path.display()))
}

fn main() -> ExitCode {
    if let Err(e) = homology_cluster::register_plot_font() {
        eprintln!("warning: {e}");
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map(String::as_str);
    let flags = match Flags::parse(args.get(1..).unwrap_or(&[])) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e:#}");
            return ExitCode::from(2);
        }
    };
    let result = match name {
        None | Some("help" | "--help" | "-h") => {
            println!("usage: cargo xtask <experiment> [options]\n\nexperiments:");
            for (name, what) in EXPERIMENTS {
                println!("  {name:<14} {what}");
            }
            return ExitCode::SUCCESS;
        }
        Some("toy") => toy::run(&flags),
        Some("cartpole") => cartpole::run(&flags),
        Some("scalability") => scalability::run(&flags),
        Some("quadrotor") => quadrotor::run(&flags),
        Some("warmstart") => warmstart::run(&flags),
        Some("humanoid") => humanoid::run(&flags),
        Some("humanoid-warmstart") => humanoid_warmstart::run(&flags),
        Some(other) => {
            eprintln!("error: unknown experiment `{other}` (try `cargo xtask help`)");
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
