//! Fuzzes the warm-start model decoder ([`memory_of_motion::WarmStartModel::decode`]) on whole files, and on
//! payloads whose header line (length, checksum, kind, system) is rebuilt so that the mutations reach the
//! bincode decoder and the model's consistency checks. A model that decodes is asked for every direct
//! prediction from a start of its dimension. Nothing may panic, abort or allocate beyond the input's size.
//!
//! Byte 0 of the input selects the mode: even, the rest is a whole file; odd, the rest is a bincode payload
//! wrapped in a valid header.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use memory_of_motion::{Method, WarmStartModel};

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The kind string a warm-start model's header carries.
const KIND: &str = "warm-start-model";

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let path = Path::new("fuzz.mom");
    let decoded = if mode & 1 == 0 {
        WarmStartModel::decode(path, rest, None)
    } else {
        // The payload's first field is the family name; the header names the same one when it decodes.
        let mut file = format!(
            "{{\"format\":\"moe-model\",\"version\":1,\"kind\":\"{KIND}\",\"system\":\"paper-cartpole\",\
             \"encoding\":\"bincode\",\"payload_len\":{},\"payload_fnv1a64\":\"{:016x}\"}}\n",
            rest.len(),
            fnv1a(rest)
        )
        .into_bytes();
        file.extend_from_slice(rest);
        WarmStartModel::decode(path, &file, None)
    };
    if let Ok(model) = decoded {
        let x0 = vec![0.1; model.nx];
        for method in [Method::Cold, Method::Mlp, Method::Knn, Method::Moe] {
            let _ = model.predict(method, &x0);
        }
        let _ = model.predict_ranked(&x0, 3);
        let _ = model.out_of_range(&x0);
    }
});
