//! `mom train`: learn the warm-start predictors from a clustered dataset (or a dataset and its labels).

use std::path::PathBuf;

use memory_of_motion::{
    EvaluationOptions, MIN_EXPERT_VALIDATION_SAMPLES, MomError, OutcomeGate, OutcomeGateParams,
    Registry, WarmStartModel, WarmStartParams, check_labels, cluster, dataset_file, read_labels,
    small_classes, test_starts,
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
    /// Also fit an outcome gate (what `--method moe-routed-M` needs): this many starts drawn from the
    /// family's start box (their own stream of `--seed`), each solved from every predictor's guess. 0: none.
    #[arg(long, default_value_t = 0)]
    outcome_gate_starts: usize,
    /// Worker threads of the outcome gate's solves.
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

struct Log(indicatif::ProgressBar);

/// The outcome gate's solves, as a progress bar.
struct Bar(indicatif::ProgressBar);

impl memory_of_motion::Progress for Bar {
    fn observe(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
}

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

/// Says which classes are too small for a validation split (their experts train on all their solutions).
fn note_small_classes(labels: &[usize]) {
    let small = small_classes(labels);
    if small.is_empty() {
        return;
    }
    let list: Vec<String> = small
        .iter()
        .take(10)
        .map(|(c, n)| format!("class {c} ({n})"))
        .collect();
    let more = if small.len() > 10 {
        format!(" and {} more", small.len() - 10)
    } else {
        String::new()
    };
    crate::note(format_args!(
        "mom: warning: {} of fewer than {MIN_EXPERT_VALIDATION_SAMPLES} solutions: {}{more}; their experts \
         train on all their solutions without a validation split (cluster with a larger --min-lifetime or \
         --cutoff-ratio for fewer, larger classes)",
        if small.len() == 1 {
            "1 class"
        } else {
            "classes"
        },
        list.join(", ")
    ));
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
        check_labels(&labels, ds.len()).map_err(|e| MomError::BadFile {
            path: path.clone(),
            message: format!(
                "{e} (the dataset {} has {})",
                args.dataset.display(),
                ds.len()
            ),
        })?;
        note_small_classes(&labels);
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
        if let Some(labels) = ds.labels() {
            note_small_classes(labels);
        }
        WarmStartModel::train(&ds, &*family, &params, &mut Log(bar.clone()))?
    };
    bar.finish_and_clear();
    let model = if args.outcome_gate_starts > 0 {
        let starts = test_starts(
            &*family,
            args.outcome_gate_starts,
            args.seed.wrapping_add(2),
        );
        let opts = EvaluationOptions {
            threads: args.threads,
            solver: family
                .solver_params()
                .unwrap_or_else(|| EvaluationOptions::default().solver),
            ..EvaluationOptions::default()
        };
        let bar = Bar(indicatif::ProgressBar::new(starts.len() as u64));
        let gate = OutcomeGate::fit(
            &*family,
            &model,
            &starts,
            &opts,
            &OutcomeGateParams {
                seed: args.seed,
                ..OutcomeGateParams::default()
            },
            &bar,
        )?;
        bar.0.finish_and_clear();
        crate::note(format_args!(
            "outcome gate on {} starts (k = {}): {}",
            gate.n_starts(),
            gate.k(),
            gate.training_outcomes()
                .iter()
                .map(|o| format!("{} {:.1} %", o.predictor, 100.0 * o.success_rate))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        model.with_outcome_gate(gate)?
    } else {
        model
    };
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
