//! Dataset generation is deterministic for a seed (bit for bit, any thread count); dataset files are
//! versioned, atomic, and refused with a clear error when corrupt, truncated or foreign.

use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{Dataset, GenerationParams, MomError, NoProgress, dataset_file, generate};

fn small(seed: u64, threads: usize) -> Dataset {
    let params = GenerationParams {
        n_starts: 4,
        solutions_per_start: 2,
        max_attempts_per_start: 6,
        max_iter: 300,
        seed,
        threads,
    };
    generate(&CartpoleFamily::random_starts(), &params, &NoProgress).unwrap()
}

#[test]
fn same_seed_same_bytes_for_any_thread_count() {
    let a = dataset_file::encode(&small(7, 1)).unwrap();
    let b = dataset_file::encode(&small(7, 2)).unwrap();
    let c = dataset_file::encode(&small(7, 3)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    let d = dataset_file::encode(&small(8, 2)).unwrap();
    assert_ne!(a, d);
}

#[test]
fn accepted_solutions_meet_the_acceptance_rule() {
    let ds = small(3, 2);
    assert!(ds.n_attempts >= ds.len());
    for i in 0..ds.len() {
        let x = ds.states_of(i);
        let xt = &x[x.len() - 4..];
        let (s, c) = xt[1].sin_cos();
        let terminal = 100.0 * (xt[0] * xt[0] + xt[2] * xt[2] + xt[3] * xt[3])
            + 100.0 * ((c + 1.0).powi(2) + s * s);
        assert!(terminal < 0.1, "solution {i}: terminal cost {terminal}");
        assert!(ds.controls_of(i).iter().all(|u| u.abs() <= 10.0));
        // The first state is the start.
        assert_eq!(&x[..4], &ds.x0s[4 * i..4 * i + 4]);
    }
}

#[test]
fn zero_start_set_is_at_the_origin() {
    let params = GenerationParams {
        n_starts: 3,
        solutions_per_start: 1,
        max_attempts_per_start: 5,
        max_iter: 500,
        seed: 1,
        threads: 2,
    };
    let ds = generate(&CartpoleFamily::zero_start(), &params, &NoProgress).unwrap();
    assert!(!ds.is_empty());
    assert!(ds.x0s.iter().all(|&v| v == 0.0));
}

#[test]
fn round_trip_and_refusals() {
    let ds = small(5, 2);
    let dir = std::env::temp_dir().join(format!("mom-dataset-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.momd");
    dataset_file::save(&path, &ds).unwrap();
    assert_eq!(dataset_file::load(&path).unwrap(), ds);
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());

    let bytes = std::fs::read(&path).unwrap();
    let message = |b: &[u8]| match dataset_file::decode(&path, b) {
        Err(MomError::BadFile { message, .. }) => message,
        other => panic!("expected a refusal, got {other:?}"),
    };
    assert!(message(b"\x93NUMPY\x01\x00{'descr'").contains("not a memory-of-motion dataset"));
    assert!(message(&bytes[..bytes.len() - 10]).contains("truncated"));
    assert!(message(&bytes[..20]).contains("truncated"));
    let mut other_version = bytes.clone();
    other_version[8] = 99;
    assert!(message(&other_version).contains("version 99"));
    let mut corrupt = bytes.clone();
    let mid = bytes.len() / 2;
    corrupt[mid] ^= 0x55;
    assert!(message(&corrupt).contains("checksum"));
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(message(&longer).contains("trailing"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn npy_export_has_numpy_headers_and_shapes() {
    let ds = small(2, 1);
    let dir = std::env::temp_dir().join(format!("mom-npy-{}", std::process::id()));
    ds.export_npy(&dir).unwrap();
    let bytes = std::fs::read(dir.join("states.npy")).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    assert_eq!(npy.shape(), &[ds.len() as u64, 50, 4]);
    let values: Vec<f64> = npy.into_vec().unwrap();
    assert_eq!(values, ds.states);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_generation_parameters_are_errors() {
    let mut params = GenerationParams {
        n_starts: 0,
        solutions_per_start: 1,
        max_attempts_per_start: 1,
        max_iter: 10,
        seed: 0,
        threads: 1,
    };
    assert!(generate(&CartpoleFamily::random_starts(), &params, &NoProgress).is_err());
    params.n_starts = 1;
    params.threads = 0;
    assert!(generate(&CartpoleFamily::random_starts(), &params, &NoProgress).is_err());
}

/// A version-1 file, written by `mom generate cartpole --zero-start --starts 4 --per-start 1 --seed 3
/// --threads 1` before datasets recorded their family's settings and clustering (commit 4c76f53).
const V1_FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/zero_start_v1.momd");

#[test]
fn version_1_files_read_as_unclustered_datasets_with_the_same_solutions() {
    let v1 = dataset_file::load(std::path::Path::new(V1_FILE)).unwrap();
    assert_eq!(v1.family, "paper-cartpole");
    assert!(v1.family_settings.is_empty());
    assert!(v1.clustering.is_none() && v1.labels().is_none());
    assert_eq!(v1.len(), 4);
    // Today's generation with the same seed gives the same solutions, bit for bit.
    let params = GenerationParams {
        n_starts: 4,
        solutions_per_start: 1,
        max_attempts_per_start: 100,
        max_iter: 1000,
        seed: 3,
        threads: 1,
    };
    let now = generate(&CartpoleFamily::zero_start(), &params, &NoProgress).unwrap();
    assert_eq!(now.states, v1.states);
    assert_eq!(now.controls, v1.controls);
    assert_eq!(now.costs, v1.costs);
    assert_eq!(now.iterations, v1.iterations);
    assert_eq!(now.description, v1.description);
    // Written again it is a version-2 file that reads back equal.
    let dir = std::env::temp_dir().join(format!("mom-v1-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("v2.momd");
    dataset_file::save(&p, &v1).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(
        &bytes[8..12],
        &dataset_file::DATASET_FORMAT_VERSION.to_le_bytes()
    );
    assert_eq!(dataset_file::load(&p).unwrap(), v1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_clustered_dataset_keeps_its_classes_through_the_file() {
    let family = CartpoleFamily::zero_start();
    let params = GenerationParams {
        n_starts: 10,
        seed: 0,
        threads: 2,
        ..GenerationParams::default()
    };
    let ds = generate(&family, &params, &NoProgress).unwrap();
    let opts = memory_of_motion::ProblemFamily::cluster_options(&family, ds.len());
    let c = memory_of_motion::cluster(&ds, &opts).unwrap();
    assert_eq!(c.options, opts);
    assert!(c.features.contains("SO(2)"));
    let ds = ds.with_clustering(c.clone()).unwrap();
    let bytes = dataset_file::encode(&ds).unwrap();
    let back = dataset_file::decode(std::path::Path::new("mem"), &bytes).unwrap();
    let got = back.clustering.as_ref().unwrap();
    assert_eq!(got.labels, c.labels);
    assert_eq!(got.h1, c.h1);
    assert_eq!(got.options, c.options);
    assert!(got.report.is_none(), "the run's report is not stored");
    assert_eq!(back, ds, "equal once read back, the report aside");
    // The registry rebuilds the zero-start family from the recorded settings.
    let f = memory_of_motion::Registry::builtin()
        .family_of(&back)
        .unwrap();
    assert_eq!(
        f.settings().unwrap(),
        memory_of_motion::ProblemFamily::settings(&family).unwrap()
    );
    // Labels that do not fit are refused.
    let mut wrong = c;
    wrong.labels.pop();
    assert!(matches!(
        back.with_clustering(wrong),
        Err(MomError::LabelCount { .. })
    ));
}

#[test]
fn an_unknown_family_is_refused_by_name() {
    let mut ds = small(1, 1);
    ds.family = "no-such-family".into();
    let bytes = dataset_file::encode(&ds).unwrap();
    let back = dataset_file::decode(std::path::Path::new("mem"), &bytes).unwrap();
    let e = memory_of_motion::Registry::builtin()
        .family_of(&back)
        .unwrap_err();
    assert!(matches!(e, MomError::UnknownFamily { ref name, .. } if name == "no-such-family"));
    assert!(e.to_string().contains("paper-cartpole"), "{e}");
    ds.family = "paper-cartpole".into();
    ds.family_settings = "{\"start_box\": 3}".into();
    let e = memory_of_motion::Registry::builtin()
        .family_of(&ds)
        .unwrap_err();
    assert!(matches!(e, MomError::BadSettings { .. }), "{e}");
}

#[test]
fn every_generation_refusal_names_its_parameter() {
    let ok = GenerationParams::default();
    assert_eq!(*ok.check().unwrap(), ok);
    type Edit = fn(&mut GenerationParams);
    let cases: [(&str, Edit); 5] = [
        ("n_starts", |p| p.n_starts = 0),
        ("solutions_per_start", |p| p.solutions_per_start = 0),
        ("max_attempts_per_start", |p| p.max_attempts_per_start = 0),
        ("max_iter", |p| p.max_iter = 0),
        ("threads", |p| p.threads = 0),
    ];
    for (name, edit) in cases {
        let mut p = ok.clone();
        edit(&mut p);
        match p.check() {
            Err(MomError::InvalidParam { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
        assert!(generate(&CartpoleFamily::zero_start(), &p, &NoProgress).is_err());
    }
}
