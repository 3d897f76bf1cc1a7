//! `mom cluster` end to end: synthetic `.npy` datasets with known homotopy classes are recovered exactly, and
//! every bad input is a clear error with exit code 2.

mod common;
use common::mom;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("mom-cli-cluster-{}", std::process::id()))
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_npy(path: &Path, data: &[f64], shape: &[u64]) {
    std::fs::write(path, memory_of_motion::npy_bytes(data, shape).unwrap()).unwrap();
}

/// Relabels by first appearance.
fn canonical(labels: &[usize]) -> Vec<usize> {
    let mut map = std::collections::HashMap::new();
    labels
        .iter()
        .map(|l| {
            let next = map.len();
            *map.entry(*l).or_insert(next)
        })
        .collect()
}

/// Runs `mom cluster` and returns `clusters.json`.
fn cluster(input: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "cluster",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "2",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = mom(&args);
    assert_eq!(code, 0, "stderr: {err}");
    serde_json::from_str(&std::fs::read_to_string(out.join("clusters.json")).unwrap()).unwrap()
}

fn labels(v: &Value) -> Vec<usize> {
    v["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

/// Bump along `dir` (a unit vector) from (-1, 0, ..) to (1, 0, ..), with +-0.02 knot noise inside.
fn bump_path(rng: &mut ChaCha8Rng, t: usize, dir: &[f64], height: f64, out: &mut Vec<f64>) {
    for k in 0..t {
        let u = k as f64 / (t - 1) as f64;
        let interior = k > 0 && k + 1 < t;
        for (d, &e) in dir.iter().enumerate() {
            let mut v = height * (PI * u).sin() * e;
            if d == 0 {
                v += -1.0 + 2.0 * u;
            }
            if interior {
                v += rng.random_range(-0.02..0.02);
            }
            out.push(v);
        }
    }
}

/// `n` paths in the plane around a disk at the origin (above: class 0, below: class 1), sharing start and goal.
fn disk(n: usize, t: usize, seed: u64) -> (Vec<f64>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut data, mut classes) = (Vec::new(), Vec::new());
    for i in 0..n {
        let class = i % 2;
        classes.push(class);
        let h = rng.random_range(0.7..0.8);
        let dir = if class == 0 { [0.0, 1.0] } else { [0.0, -1.0] };
        bump_path(&mut rng, t, &dir, h, &mut data);
    }
    (data, classes)
}

/// `n` paths in 3-D from (-1, 0, 0) to (1, 0, 0) past a vertical pole on the z axis (beside it: +y or -y)
/// and a horizontal bar along y through the pole's middle (over it: +z, under it: -z): four classes.
fn pole_and_bar(n: usize, t: usize, seed: u64) -> (Vec<f64>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dirs = [
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let (mut data, mut classes) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let class = rng.random_range(0..4usize);
        classes.push(class);
        let h = rng.random_range(0.9..1.0);
        bump_path(&mut rng, t, &dirs[class], h, &mut data);
    }
    (data, classes)
}

#[test]
fn disk_paths_are_recovered_with_report_and_plots() {
    let dir = tmp("disk");
    let (n, t) = (16, 12);
    let (data, classes) = disk(n, t, 3);
    let input = dir.join("disk.npy");
    write_npy(&input, &data, &[n as u64, t as u64, 2]);
    let out = dir.join("out");
    let v = cluster(&input, &out, &[]);
    assert_eq!(v["num_clusters"], 2, "{v}");
    assert_eq!(labels(&v), canonical(&classes));
    assert_eq!(v["n_segments"], n * (t - 1));
    assert!(v["separating_distance"].as_f64().unwrap() > 0.0);
    assert!(!v["h1"].as_array().unwrap().is_empty());
    for key in [
        "preprocess_s",
        "segment_matrix_s",
        "persistence_s",
        "pairwise_s",
        "read_s",
    ] {
        assert!(v["timings"][key].as_f64().unwrap() >= 0.0, "{key}");
    }
    assert!(v["warnings"].is_array());
    for stem in ["diagram", "barcode", "trajectories"] {
        for ext in ["svg", "png"] {
            let p = out.join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
    }
    // Selecting one dimension only (the x coordinate, identical for both classes) sees no hole.
    let v = cluster(
        &input,
        &dir.join("x_only"),
        &["--dims", "0", "--plot-dims", "0,0"],
    );
    assert_eq!(v["num_clusters"], 1);
    // A stricter minimum lifetime than the hole's lifetime gives one cluster.
    let v = cluster(&input, &dir.join("strict"), &["--min-lifetime", "5"]);
    assert_eq!(v["num_clusters"], 1);
}

#[test]
fn pole_and_bar_paths_are_recovered_in_3d() {
    let dir = tmp("pole");
    let (n, t) = (24, 11);
    let (data, classes) = pole_and_bar(n, t, 5);
    for c in 0..4 {
        assert!(classes.contains(&c));
    }
    let input = dir.join("pole.npy");
    write_npy(&input, &data, &[n as u64, t as u64, 3]);
    let v = cluster(&input, &dir.join("out"), &["--plot-dims", "1,2"]);
    assert_eq!(v["num_clusters"], 4, "{}", v["half_life"]);
    assert_eq!(labels(&v), canonical(&classes));
    // Persistence on every second trajectory and knot still labels all of them.
    let v = cluster(
        &input,
        &dir.join("strided"),
        &["--filtration-stride", "2", "--filtration-knot-stride", "2"],
    );
    assert_eq!(v["n_filtration_trajectories"], n / 2);
    assert_eq!(v["num_clusters"], 4, "{}", v["half_life"]);
    assert_eq!(labels(&v), canonical(&classes));
}

fn expect_error(args: &[&str], needle: &str) {
    let (code, _, err) = mom(args);
    assert_eq!(code, 2, "stderr: {err}");
    assert!(err.contains(needle), "`{needle}` not in: {err}");
}

#[test]
fn bad_inputs_are_clear_errors() {
    let dir = tmp("bad");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let case = |name: &str, data: &[f64], shape: &[u64]| {
        let p = dir.join(name);
        write_npy(&p, data, shape);
        p.to_str().unwrap().to_owned()
    };
    // Not 3-D.
    let p = case("flat.npy", &[0.0; 12], &[3, 4]);
    expect_error(&["cluster", &p, "--out", o], "expected 3-D");
    // One trajectory; one knot.
    let p = case("one.npy", &[0.0; 8], &[1, 4, 2]);
    expect_error(&["cluster", &p, "--out", o], "at least 2");
    let p = case("knot.npy", &[0.0; 8], &[4, 1, 2]);
    expect_error(&["cluster", &p, "--out", o], "1 knots");
    // NaN and inf, named by trajectory and knot.
    let (mut data, _) = disk(4, 5, 1);
    data[(2 * 5 + 3) * 2 + 1] = f64::NAN;
    let p = case("nan.npy", &data, &[4, 5, 2]);
    expect_error(&["cluster", &p, "--out", o], "trajectory 2, knot 3");
    data[(2 * 5 + 3) * 2 + 1] = 0.0;
    data[(5 + 4) * 2] = f64::NEG_INFINITY; // trajectory 1, knot 4
    let p = case("inf.npy", &data, &[4, 5, 2]);
    expect_error(&["cluster", &p, "--out", o], "trajectory 1, knot 4");
    // Too large for the memory limit: refused with the numbers before reading.
    let (data, _) = disk(40, 30, 1);
    let p = case("big.npy", &data, &[40, 30, 2]);
    expect_error(
        &["cluster", &p, "--out", o, "--max-memory-gib", "0.0001"],
        "1160 segments",
    );
    // Not a dataset at all; missing file; float32.
    let junk = dir.join("junk.bin");
    std::fs::write(&junk, b"hello world, not data").unwrap();
    expect_error(
        &["cluster", junk.to_str().unwrap(), "--out", o],
        "bad magic",
    );
    expect_error(
        &["cluster", "/nonexistent/x.npy", "--out", o],
        "/nonexistent/x.npy",
    );
    let f32_path = dir.join("f32.npy");
    {
        use npyz::WriterBuilder;
        let mut buf = Vec::new();
        let mut w = npyz::WriteOptions::<f32>::new()
            .default_dtype()
            .shape(&[2, 2, 1])
            .writer(&mut buf)
            .begin_nd()
            .unwrap();
        w.extend([0.0f32, 1.0, 2.0, 3.0]).unwrap();
        w.finish().unwrap();
        std::fs::write(&f32_path, buf).unwrap();
    }
    expect_error(
        &["cluster", f32_path.to_str().unwrap(), "--out", o],
        "float64",
    );
    // Bad options.
    let (data, _) = disk(4, 5, 1);
    let p = case("ok.npy", &data, &[4, 5, 2]);
    expect_error(&["cluster", &p, "--out", o, "--dims", "0,7"], "dimension 7");
    expect_error(&["cluster", &p, "--out", o, "--scale", "1"], "weights");
    expect_error(&["cluster", &p, "--out", o, "--so2"], "paper-cartpole");
    expect_error(
        &["cluster", &p, "--out", o, "--plot-dims", "0,5"],
        "--plot-dims",
    );
}

#[test]
fn cartpole_dataset_is_read_in_so2_form_and_split_by_swing_direction() {
    let dir = tmp("cartpole");
    let ds = dir.join("zero.momd");
    let (code, _, err) = mom(&[
        "generate",
        "cartpole",
        "--zero-start",
        "--starts",
        "12",
        "--per-start",
        "1",
        "--seed",
        "1",
        "--threads",
        "2",
        "--out",
        ds.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let data = memory_of_motion::dataset_file::load(&ds).unwrap();
    let n = data.len();
    // Swing direction: the sign of the final angle.
    let dirs: Vec<usize> = (0..n)
        .map(|i| usize::from(data.states_of(i)[data.horizon * 4 + 1] < 0.0))
        .collect();
    assert!(dirs.contains(&0) && dirs.contains(&1), "{dirs:?}");
    let scale = "1,1,1,0.2,0.2";
    let v = cluster(&ds, &dir.join("so2"), &["--scale", scale]);
    assert_eq!(v["shape"], serde_json::json!([n, data.horizon + 1, 5]));
    assert!(v["input_description"].as_str().unwrap().contains("SO(2)"));
    assert_eq!(v["num_clusters"], 2, "{}", v["half_life"]);
    assert_eq!(labels(&v), canonical(&dirs));
    // Without the SO(2) map the raw angle is used (4 dims).
    let v = cluster(&ds, &dir.join("raw"), &["--no-so2"]);
    assert_eq!(v["shape"], serde_json::json!([n, data.horizon + 1, 4]));
}
