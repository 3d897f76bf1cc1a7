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
