//! `mom train`: learn the warm-start predictors from a dataset and its class labels.

use std::path::PathBuf;

use memory_of_motion::{MomError, ProblemKind, WarmStartModel, WarmStartParams, dataset_file};

#[derive(clap::Args)]
pub struct TrainArgs {
    /// The dataset file (from `mom generate`).
    dataset: PathBuf,
    /// Class labels: `clusters.json` from `mom cluster` (key `labels`) or a JSON array, one per solution.
    #[arg(long)]
    labels: PathBuf,
    /// Output model file.
    #[arg(long)]
    out: PathBuf,
    /// Seed of every random choice of the training.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

struct Log(indicatif::ProgressBar);

impl moe::TrainObserver for Log {
    fn on_epoch(&mut self, info: &moe::EpochInfo<'_>) {
        self.0.set_message(format!(
            "{}: epoch {} loss {:.4e}",
            info.model,
            info.epoch + 1,
            info.train_loss
        ));
        self.0.tick();
    }
    fn on_end(&mut self, model: &str, report: &moe::TrainReport) {
        self.0.println(format!(
            "trained {model}: {} epochs, best loss {:.4e}",
            report.epochs_run, report.best_loss
        ));
    }
}

fn read_labels(path: &PathBuf) -> Result<Vec<usize>, MomError> {
    let bad = |message: String| MomError::BadFile {
        path: path.clone(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|source| MomError::Io {
        path: path.clone(),
        source,
    })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON: {e}")))?;
    let arr = match &v {
        serde_json::Value::Array(a) => a,
        serde_json::Value::Object(o) => {
            o.get("labels").and_then(|l| l.as_array()).ok_or_else(|| {
                bad("expected a JSON array or an object with an array `labels`".into())
            })?
        }
        _ => {
            return Err(bad(
                "expected a JSON array or an object with an array `labels`".into(),
            ));
        }
    };
    arr.iter()
        .enumerate()
        .map(|(i, l)| {
            l.as_u64()
                .map(|x| x as usize)
                .ok_or_else(|| bad(format!("label {i} is not a non-negative integer")))
        })
        .collect()
}

pub fn run_train(args: &TrainArgs) -> Result<(), MomError> {
    let ds = dataset_file::load(&args.dataset)?;
    let labels = read_labels(&args.labels)?;
    let cold = ProblemKind::from_name(&ds.system)
        .map(|k| k.cold_control().as_slice().to_vec())
        .unwrap_or_else(|_| {
            if ds.system == "quadrotor-maze" {
                vec![dynamics::QuadrotorParams::default().hover_thrust(); ds.nu]
            } else {
                vec![0.0; ds.nu]
            }
        });
    let bar = indicatif::ProgressBar::new_spinner();
    let model = WarmStartModel::train(
        &ds,
        &labels,
        &cold,
        &WarmStartParams::default().seeded(args.seed),
        &mut Log(bar.clone()),
    )?;
    bar.finish_and_clear();
    model.save(&args.out)?;
    let (moe, mlp) = model.parameter_counts();
    eprintln!(
        "trained on {} solutions of `{}` in {} classes (mixture {moe} parameters, MLP {mlp}) -> {}",
        ds.len(),
        ds.system,
        model.moe.n_clusters(),
        args.out.display()
    );
    Ok(())
}
