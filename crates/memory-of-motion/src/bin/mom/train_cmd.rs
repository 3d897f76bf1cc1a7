//! `mom train`: learn the warm-start predictors from a clustered dataset (or a dataset and its labels).

use std::path::PathBuf;

use memory_of_motion::{
    MomError, Registry, WarmStartModel, WarmStartParams, check_labels, cluster, dataset_file,
    read_labels,
};

#[derive(clap::Args)]
pub struct TrainArgs {
    /// The dataset file: clustered (`labelled.momd` from `mom cluster`) or not (from `mom generate`; then it is
    /// clustered here with the family's defaults unless `--labels` is given).
    dataset: PathBuf,
    /// Class labels in place of the dataset's: `clusters.json` from `mom cluster` (key `labels`) or a JSON
    /// array, one per solution.
    #[arg(long)]
    labels: Option<PathBuf>,
    /// Output model file.
    #[arg(long)]
    out: PathBuf,
    /// Seed of every random choice of the training.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

struct Log(indicatif::ProgressBar);

impl moe::TrainObserver for Log {
    fn observe(&mut self, info: &moe::EpochInfo<'_>) {
        self.0.set_message(format!(
            "{}: epoch {} loss {:.4e}",
            info.model,
            info.epoch + 1,
            info.train_loss
        ));
        self.0.tick();
    }
    fn observe_final(&mut self, model: &str, report: &moe::TrainReport) {
        self.0.println(format!(
            "trained {model}: {} epochs, best loss {:.4e}",
            report.epochs_run, report.best_loss
        ));
    }
}

pub fn run_train(args: &TrainArgs) -> Result<(), MomError> {
    // The model file's place is checked before the training.
    crate::output::check_output_file(&args.out)?;
    let mut ds = dataset_file::load(&args.dataset)?;
    let family = Registry::builtin().family_of(&ds)?;
    let params = WarmStartParams::default().seeded(args.seed);
    let bar = indicatif::ProgressBar::new_spinner();
    let model = if let Some(path) = &args.labels {
        let labels = read_labels(path)?;
        check_labels(&labels, ds.len())?;
        WarmStartModel::train_with_labels(
            &ds,
            &labels,
            family.cold_control().as_slice(),
            &params,
            &mut Log(bar.clone()),
        )?
    } else {
        if ds.clustering.is_none() {
            bar.set_message("clustering with the family's defaults");
            let c = cluster(&ds, &family.cluster_options(ds.len()).threads(2))?;
            crate::note(format_args!(
                "{} is not clustered: {} classes with the family's default options",
                args.dataset.display(),
                c.num_clusters
            ));
            ds = ds.with_clustering(c)?;
        }
        WarmStartModel::train(&ds, &*family, &params, &mut Log(bar.clone()))?
    };
    bar.finish_and_clear();
    model.save(&args.out)?;
    let (moe, mlp) = model.parameter_counts();
    crate::note(format_args!(
        "trained on {} solutions of `{}` in {} classes (mixture {moe} parameters, MLP {mlp}) -> {}",
        ds.len(),
        ds.family,
        model.moe.n_clusters(),
        args.out.display()
    ));
    Ok(())
}
