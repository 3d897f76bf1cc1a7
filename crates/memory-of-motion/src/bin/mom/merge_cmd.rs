//! `mom merge`: the dataset of a sharded generation run from its shard files.

use std::path::{Path, PathBuf};

use memory_of_motion::{MomError, dataset_file, merge_files};

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shard files of one run (`mom generate --shard I/N`), all N of them, in any order.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Output dataset file (byte for byte the one `mom generate` without shards writes).
    #[arg(long)]
    out: PathBuf,
    /// Also export `states.npy`, `controls.npy` and `x0s.npy` into this folder.
    #[arg(long)]
    npy: Option<PathBuf>,
}

pub fn run_merge(args: &MergeArgs) -> Result<(), MomError> {
    if let Some(p) = args.shards.iter().find(|p| **p == args.out) {
        return Err(MomError::InvalidInput(format!(
            "--out {}: is one of the shards to merge",
            p.display()
        )));
    }
    crate::output::check_output_file(&args.out)?;
    let npy = args
        .npy
        .as_deref()
        .map(crate::output::Staging::new)
        .transpose()?;
    let ds = merge_files(&args.shards)?;
    if ds.is_empty() {
        return Err(MomError::InvalidInput(format!(
            "no solution accepted in the {} shards: {} attempts from {} starts; {} not written",
            args.shards.len(),
            ds.n_attempts,
            ds.n_starts,
            args.out.display()
        )));
    }
    if let Some(mut stage) = npy {
        let tmp = stage.path("states.npy");
        let dir = tmp.parent().unwrap_or(Path::new(".")).to_path_buf();
        stage.path("controls.npy");
        stage.path("x0s.npy");
        stage.run(|| ds.export_npy(&dir))?;
        dataset_file::save(&args.out, &ds)?;
        stage.commit()?;
    } else {
        dataset_file::save(&args.out, &ds)?;
    }
    crate::note(format_args!(
        "{} shards: {} solutions from {} starts ({} attempts) -> {}",
        args.shards.len(),
        ds.len(),
        ds.n_starts,
        ds.n_attempts,
        args.out.display()
    ));
    Ok(())
}
