//! `cargo xtask scalability`.

use anyhow::Result;

pub fn run(_args: &crate::Flags) -> Result<()> {
    anyhow::bail!("not yet")
}
