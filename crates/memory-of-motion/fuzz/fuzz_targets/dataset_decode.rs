//! Fuzzes the dataset decoder ([`memory_of_motion::dataset_file::decode`]) on whole files, and on payloads
//! whose header (length, checksum) is fixed up so that the mutations reach the bincode decoder and the
//! consistency checks. Decoding may fail; it must never panic, abort or allocate beyond the input's size.
//!
//! Byte 0 of the input selects the mode: even, the rest is a whole file; odd, the rest is a payload wrapped
//! in a valid version-2 (bit 1 clear) or version-1 (bit 1 set) header.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use memory_of_motion::dataset_file;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let path = Path::new("fuzz.momd");
    let decoded = if mode & 1 == 0 {
        dataset_file::decode(path, rest)
    } else {
        let version: u32 = if mode & 2 == 0 { 2 } else { 1 };
        let mut file = b"MOMDATA\0".to_vec();
        file.extend_from_slice(&version.to_le_bytes());
        file.extend_from_slice(&(rest.len() as u64).to_le_bytes());
        file.extend_from_slice(&fnv1a(rest).to_le_bytes());
        file.extend_from_slice(rest);
        dataset_file::decode(path, &file)
    };
    if let Ok(ds) = decoded {
        // A decoded dataset is consistent: its accessors and re-encoding never panic, and it round-trips.
        for i in 0..ds.len() {
            let _ = (ds.states_of(i), ds.controls_of(i));
        }
        let bytes = dataset_file::encode(&ds).expect("a decoded dataset encodes");
        let again = dataset_file::decode(path, &bytes).expect("a re-encoded dataset decodes");
        assert!(again == ds, "the dataset does not round-trip");
    }
});
