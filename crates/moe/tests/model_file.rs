//! Model files: round trip in both encodings, and refusal of corrupt, truncated, foreign
//! format/version/kind/system files.

use std::path::PathBuf;

use moe::{
    ConcatRegressor, Encoding, GatingNetwork, KnnParams, KnnRegressor, Matrix, MixtureOfExperts,
    MlpParams, MlpRegressor, MoeError, NoTrainObserver, Regressor, read_header, read_model,
    write_model,
};

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("moe-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
    fn path(&self, f: &str) -> PathBuf {
        self.0.join(f)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn data() -> (Matrix, Matrix, Vec<usize>) {
    let xs: Vec<[f64; 2]> = (0..120)
        .map(|i| [(i as f64 * 0.618).fract() - 0.5, (i as f64 * 0.755).fract()])
        .collect();
    let ys: Vec<[f64; 3]> = xs.iter().map(|x| [x[0] + x[1], x[0] * x[1], 2.0]).collect();
    let labels = xs.iter().map(|x| usize::from(x[0] > 0.0)).collect();
    (
        Matrix::from_rows(&xs).unwrap(),
        Matrix::from_rows(&ys).unwrap(),
        labels,
    )
}

fn mlp() -> MlpRegressor {
    let (x, y, _) = data();
    MlpParams::new()
        .hidden_layers(vec![8])
        .max_epochs(3)
        .check()
        .unwrap()
        .fit(&x, &y)
        .unwrap()
}

/// FNV-1a 64 (the checksum in the header), recomputed to forge consistent-looking files.
fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn split(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let nl = bytes.iter().position(|&b| b == b'\n').unwrap();
    (
        serde_json::from_slice(&bytes[..nl]).unwrap(),
        bytes[nl + 1..].to_vec(),
    )
}

fn join(header: &serde_json::Value, payload: &[u8]) -> Vec<u8> {
    let mut out = serde_json::to_vec(header).unwrap();
    out.push(b'\n');
    out.extend_from_slice(payload);
    out
}

#[test]
fn round_trip_every_model_in_both_encodings() {
    let dir = TempDir::new("round-trip");
    let (x, y, labels) = data();
    let m = mlp();
    let knn = KnnParams::new().check().unwrap().fit(&x, &y).unwrap();
    let g = MlpParams::gating().max_epochs(3).check().unwrap();
    let gate = GatingNetwork::fit(&g, &x, &labels, 2, &mut NoTrainObserver).unwrap();
    let e = MlpParams::expert().max_epochs(3).check().unwrap();
    let moe = MixtureOfExperts::fit(&x, &y, &labels, &e, &g, &mut NoTrainObserver).unwrap();
    let pair_moe =
        MixtureOfExperts::fit_with(&x, &y, &labels, &g, &mut NoTrainObserver, |_, xc, yc, _| {
            ConcatRegressor::new(
                e.fit(xc, &yc.select_columns(0..2)?)?,
                e.fit(xc, &yc.select_columns(2..3)?)?,
            )
        })
        .unwrap();
    let q = [0.1, 0.7];
    for enc in [Encoding::Json, Encoding::Bincode] {
        let p = dir.path("mlp.model");
        write_model(&p, &m, "quadrotor-maze", enc).unwrap();
        let (h, back): (_, MlpRegressor) = read_model(&p, Some("quadrotor-maze")).unwrap();
        assert_eq!(back, m);
        assert_eq!(h.kind, "mlp-regressor");
        assert_eq!(h.system, "quadrotor-maze");
        assert_eq!(h.encoding, enc);
        assert_eq!(read_header(&p).unwrap(), h);

        write_model(&p, &knn, "s", enc).unwrap();
        let (_, back): (_, KnnRegressor) = read_model(&p, None).unwrap();
        assert_eq!(back, knn);
        write_model(&p, &gate, "s", enc).unwrap();
        let (_, back): (_, GatingNetwork) = read_model(&p, None).unwrap();
        assert_eq!(back, gate);
        write_model(&p, &moe, "s", enc).unwrap();
        let (h, back): (_, MixtureOfExperts<MlpRegressor>) = read_model(&p, None).unwrap();
        assert_eq!(h.kind, "mixture-of-experts(mlp-regressor)");
        assert_eq!(back.predict(&q).unwrap(), moe.predict(&q).unwrap());
        assert_eq!(back, moe);
        write_model(&p, &pair_moe, "s", enc).unwrap();
        type Pair = MixtureOfExperts<ConcatRegressor<MlpRegressor, MlpRegressor>>;
        let (_, back): (_, Pair) = read_model(&p, None).unwrap();
        assert_eq!(back, pair_moe);
    }
    // Atomic write leaves no temporary file behind.
    let names: Vec<_> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("mlp.model")]);
}

#[test]
fn refuses_foreign_and_damaged_files() {
    let dir = TempDir::new("refuse");
    let m = mlp();
    let p = dir.path("m.model");
    for enc in [Encoding::Json, Encoding::Bincode] {
        write_model(&p, &m, "quadrotor-maze", enc).unwrap();
        let good = std::fs::read(&p).unwrap();
        let bad = dir.path("bad.model");

        // Another system, another kind.
        let err = read_model::<MlpRegressor>(&p, Some("cartpole")).unwrap_err();
        assert!(
            matches!(&err, MoeError::SystemMismatch { found, .. } if found == "quadrotor-maze"),
            "{err}"
        );
        let err = read_model::<KnnRegressor>(&p, None).unwrap_err();
        assert!(matches!(err, MoeError::KindMismatch { .. }), "{err}");

        // Truncated.
        std::fs::write(&bad, &good[..good.len() - 7]).unwrap();
        let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
        assert!(matches!(err, MoeError::Truncated { .. }), "{err}");
        std::fs::write(&bad, &good[..20]).unwrap();
        assert!(matches!(
            read_model::<MlpRegressor>(&bad, None),
            Err(MoeError::NotAModelFile { .. })
        ));

        // One flipped bit in the payload.
        let mut flipped = good.clone();
        let last = flipped.len() - 3;
        flipped[last] ^= 0x10;
        std::fs::write(&bad, &flipped).unwrap();
        let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
        assert!(
            matches!(&err, MoeError::Corrupt { reason, .. } if reason.contains("checksum")),
            "{err}"
        );

        // Trailing garbage.
        let mut longer = good.clone();
        longer.extend_from_slice(b"xx");
        std::fs::write(&bad, &longer).unwrap();
        assert!(matches!(
            read_model::<MlpRegressor>(&bad, None),
            Err(MoeError::Corrupt { .. })
        ));

        // Another version, another format.
        let (mut h, payload) = split(&good);
        h["version"] = serde_json::json!(2);
        std::fs::write(&bad, join(&h, &payload)).unwrap();
        let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
        assert!(
            matches!(
                err,
                MoeError::VersionMismatch {
                    found: 2,
                    supported: 1,
                    ..
                }
            ),
            "{err}"
        );
        let (mut h, payload) = split(&good);
        h["format"] = serde_json::json!("other-model");
        std::fs::write(&bad, join(&h, &payload)).unwrap();
        let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
        assert!(matches!(err, MoeError::NotAModelFile { .. }), "{err}");

        // Payload that fails to decode although its checksum is consistent.
        let (mut h, _) = split(&good);
        let junk = b"\xff\xfe\xfd not a model".to_vec();
        h["payload_len"] = serde_json::json!(junk.len());
        h["payload_fnv1a64"] = serde_json::json!(format!("{:016x}", fnv(&junk)));
        std::fs::write(&bad, join(&h, &junk)).unwrap();
        let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
        assert!(
            matches!(&err, MoeError::Corrupt { reason, .. } if reason.contains("decode")),
            "{err}"
        );
    }

    // A well-formed payload describing an inconsistent model (one weight missing).
    write_model(&p, &m, "s", Encoding::Json).unwrap();
    let (mut h, payload) = split(&std::fs::read(&p).unwrap());
    let mut model: serde_json::Value = serde_json::from_slice(&payload).unwrap();
    model["mlp"]["params"].as_array_mut().unwrap().pop();
    let payload = serde_json::to_vec(&model).unwrap();
    h["payload_len"] = serde_json::json!(payload.len());
    h["payload_fnv1a64"] = serde_json::json!(format!("{:016x}", fnv(&payload)));
    let bad = dir.path("bad.model");
    std::fs::write(&bad, join(&h, &payload)).unwrap();
    let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
    assert!(
        matches!(&err, MoeError::Corrupt { reason, .. } if reason.contains("inconsistent")),
        "{err}"
    );

    // A zero standardisation scale is refused too.
    write_model(&p, &m, "s", Encoding::Json).unwrap();
    let (mut h, payload) = split(&std::fs::read(&p).unwrap());
    let mut model: serde_json::Value = serde_json::from_slice(&payload).unwrap();
    model["input"]["scale"][0] = serde_json::json!(0.0);
    let payload = serde_json::to_vec(&model).unwrap();
    h["payload_len"] = serde_json::json!(payload.len());
    h["payload_fnv1a64"] = serde_json::json!(format!("{:016x}", fnv(&payload)));
    std::fs::write(&bad, join(&h, &payload)).unwrap();
    let err = read_model::<MlpRegressor>(&bad, None).unwrap_err();
    assert!(
        matches!(&err, MoeError::Corrupt { reason, .. } if reason.contains("scale")),
        "{err}"
    );

    // Deserialising around `read_model` skips validation, but predicting still errors cleanly.
    let mut raw: serde_json::Value = serde_json::to_value(&m).unwrap();
    raw["mlp"]["params"].as_array_mut().unwrap().pop();
    let broken: MlpRegressor = serde_json::from_value(raw).unwrap();
    let err = broken.predict(&[0.0, 0.0]).unwrap_err();
    assert!(matches!(err, MoeError::DimensionMismatch { .. }), "{err}");

    // Not a model file at all; a missing file.
    std::fs::write(&bad, b"\x00\x01\x02binary junk without newline").unwrap();
    assert!(matches!(
        read_model::<MlpRegressor>(&bad, None),
        Err(MoeError::NotAModelFile { .. })
    ));
    std::fs::write(&bad, b"{\"hello\": 1}\n").unwrap();
    assert!(matches!(
        read_model::<MlpRegressor>(&bad, None),
        Err(MoeError::NotAModelFile { .. })
    ));
    let err = read_model::<MlpRegressor>(dir.path("missing.model"), None).unwrap_err();
    assert!(matches!(err, MoeError::Io { .. }), "{err}");
}

/// A bincode model file whose payload is `payload`, with a header (length, checksum) that matches it.
fn forged(valid: &[u8], payload: &[u8]) -> Vec<u8> {
    let (mut h, _) = split(valid);
    h["payload_len"] = payload.len().into();
    h["payload_fnv1a64"] = format!("{:016x}", fnv(payload)).into();
    join(&h, payload)
}

/// Issue 15: a payload with a valid checksum claiming a length of 2^62 aborted the reader ("memory
/// allocation of 4611686018427387904 bytes failed"); every position of such a length is now an error.
/// Fixed in a8da2f8.
#[test]
fn crafted_length_of_2_pow_62_is_an_error_not_an_abort() {
    let dir = TempDir::new("crafted-length");
    let p = dir.path("m.bin");
    write_model(&p, &mlp(), "s", Encoding::Bincode).unwrap();
    let valid = std::fs::read(&p).unwrap();
    let (_, payload) = split(&valid);
    let mut long = vec![253u8];
    long.extend_from_slice(&(1u64 << 62).to_le_bytes());
    for i in 0..payload.len() {
        let mut bad = payload[..i].to_vec();
        bad.extend_from_slice(&long);
        bad.extend_from_slice(&payload[i + 1..]);
        std::fs::write(&p, forged(&valid, &bad)).unwrap();
        // Ok is possible only where the byte was not a length; no panic or abort anywhere.
        let _ = read_model::<MlpRegressor>(&p, None);
    }
    let mut bad = long.clone();
    bad.extend_from_slice(&payload[1..]);
    std::fs::write(&p, forged(&valid, &bad)).unwrap();
    assert!(read_model::<MlpRegressor>(&p, None).is_err());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
    /// Random byte corruptions of a valid bincode model file (checksum fixed up, so the decoder sees them)
    /// give errors or a valid model, never a panic or an abort.
    #[test]
    fn random_corruptions_of_a_model_file_never_panic(
        edits in proptest::collection::vec((0usize..4096, proptest::prelude::any::<u8>()), 1..8)
    ) {
        use std::sync::OnceLock;
        static VALID: OnceLock<Vec<u8>> = OnceLock::new();
        let valid = VALID.get_or_init(|| {
            let dir = TempDir::new("proptest-valid");
            let p = dir.path("m.bin");
            write_model(&p, &mlp(), "s", Encoding::Bincode).unwrap();
            std::fs::read(&p).unwrap()
        });
        let (_, mut payload) = split(valid);
        for (i, b) in edits {
            let i = i % payload.len();
            payload[i] = b;
        }
        let dir = TempDir::new("proptest");
        let p = dir.path("m.bin");
        std::fs::write(&p, forged(valid, &payload)).unwrap();
        let _ = read_model::<MlpRegressor>(&p, None);
    }
}
