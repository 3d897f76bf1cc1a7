//! `mom train` and `mom warmstart` from the project's dataset files, with clear errors on bad input.

mod common;
use common::mom;

#[test]
fn train_then_warmstart_and_refusals() {
    let dir = std::env::temp_dir().join(format!("mom-train-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ds = dir.join("zero.momd");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let (code, _, err) = mom(&[
        "generate",
        "cartpole",
        "--zero-start",
        "--starts",
        "24",
        "--per-start",
        "1",
        "--seed",
        "2",
        "--out",
        &s(&ds),
    ]);
    assert_eq!(code, 0, "{err}");
    // Labels by the sign of the final angle (what clustering finds for this set).
    let data = memory_of_motion::dataset_file::load(&ds).unwrap();
    let labels: Vec<usize> = (0..data.len())
        .map(|i| {
            let x = data.states_of(i);
            usize::from(x[x.len() - 3] > 0.0)
        })
        .collect();
    let first = labels[0];
    let labels: Vec<usize> = labels.iter().map(|&l| usize::from(l != first)).collect();
    assert!(
        labels.contains(&1),
        "the zero-start set should swing both ways"
    );
    let labels_path = dir.join("clusters.json");
    std::fs::write(
        &labels_path,
        serde_json::json!({ "labels": labels }).to_string(),
    )
    .unwrap();
    let model = dir.join("model.mom");
    let (code, _, err) = mom(&[
        "train",
        &s(&ds),
        "--labels",
        &s(&labels_path),
        "--out",
        &s(&model),
    ]);
    assert_eq!(code, 0, "{err}");

    let (code, out, err) = mom(&[
        "warmstart",
        "--model",
        &s(&model),
        "--x0",
        "0,0,0,0",
        "--json",
        "--solve",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["system"], "paper-cartpole");
    assert_eq!(v["xs"].as_array().unwrap().len(), 50);
    assert_eq!(v["us"].as_array().unwrap().len(), 49);
    assert_eq!(v["solution"]["converged"], true);
    for method in ["cold", "mlp", "knn"] {
        let (code, _, err) = mom(&[
            "warmstart",
            "--model",
            &s(&model),
            "--x0",
            "0,0,0,0",
            "--method",
            method,
            "--json",
        ]);
        assert_eq!(code, 0, "{method}: {err}");
    }

    // The routed method needs an outcome gate: a clear error without one, a solve with one.
    let routed = [
        "warmstart",
        "--model",
        &s(&model),
        "--x0",
        "0.1,0.2,0,0",
        "--method",
        "moe-routed-20",
        "--json",
        "--solve",
    ];
    let (code, _, err) = mom(&routed);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("outcome gate"), "{err}");
    let gated = dir.join("gated.mom");
    let (code, _, err) = mom(&[
        "train",
        &s(&ds),
        "--labels",
        &s(&labels_path),
        "--out",
        &s(&gated),
        "--outcome-gate-starts",
        "6",
        "--threads",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("outcome gate on 6 starts"), "{err}");
    let mut routed = routed.map(str::to_owned);
    routed[2] = s(&gated);
    let routed: Vec<&str> = routed.iter().map(String::as_str).collect();
    let (code, out, err) = mom(&routed);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["method"], "moe-routed-20");
    assert!(v["solution"]["iterations"].as_u64().is_some(), "{v}");

    // Bad input: clear errors, exit code 2.
    let (code, _, err) = mom(&["warmstart", "--model", &s(&model), "--x0", "0,0,0"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("3 entries") && err.contains("4 states"),
        "{err}"
    );
    let (code, _, err) = mom(&[
        "warmstart",
        "--model",
        &s(&model),
        "--x0",
        "0,0,0,0",
        "--method",
        "oracle",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown method"), "{err}");
    let (code, _, err) = mom(&["warmstart", "--model", &s(&ds), "--x0", "0,0,0,0"]);
    assert_eq!(code, 2, "a dataset is not a model: {err}");
    let mut bytes = std::fs::read(&model).unwrap();
    let n = bytes.len();
    bytes.truncate(n / 2);
    let truncated = dir.join("truncated.mom");
    std::fs::write(&truncated, &bytes).unwrap();
    let (code, _, err) = mom(&["warmstart", "--model", &s(&truncated), "--x0", "0,0,0,0"]);
    assert_eq!(code, 2, "{err}");
    // An empty class (labels 0 and 2, no 1).
    let gap: Vec<usize> = labels.iter().map(|&l| 2 * l).collect();
    std::fs::write(&labels_path, serde_json::to_string(&gap).unwrap()).unwrap();
    let (code, _, err) = mom(&[
        "train",
        &s(&ds),
        "--labels",
        &s(&labels_path),
        "--out",
        &s(&model),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.to_lowercase().contains("empty") || err.contains("no samples"),
        "{err}"
    );
    // Labels of the wrong length.
    std::fs::write(&labels_path, "[0, 1]").unwrap();
    let (code, _, err) = mom(&[
        "train",
        &s(&ds),
        "--labels",
        &s(&labels_path),
        "--out",
        &s(&model),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("labels for"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_model_of_another_system_is_refused() {
    // The model file's header names its system; loading with an expected system checks it.
    let dir = std::env::temp_dir().join(format!("mom-foreign-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = memory_of_motion::GenerationParams {
        n_starts: 6,
        solutions_per_start: 1,
        max_attempts_per_start: 3,
        max_iter: 500,
        seed: 4,
        threads: 1,
    };
    let ds = memory_of_motion::generate(
        &memory_of_motion::families::CartpoleFamily::zero_start(),
        &params,
        &memory_of_motion::NoProgress,
    )
    .unwrap();
    let labels = vec![0; ds.len()];
    let model = memory_of_motion::WarmStartModel::train_with_labels(
        &ds,
        &labels,
        &[0.0],
        &memory_of_motion::WarmStartParams::default(),
        &mut moe::NoTrainObserver,
    )
    .unwrap();
    let path = dir.join("m.mom");
    model.save(&path).unwrap();
    assert!(memory_of_motion::WarmStartModel::load(&path, Some("paper-cartpole")).is_ok());
    let err = memory_of_motion::WarmStartModel::load(&path, Some("quadrotor-maze")).unwrap_err();
    assert!(
        err.to_string().contains("quadrotor-maze") || err.to_string().contains("system"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
