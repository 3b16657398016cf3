//! Inputs the fuzzer (fuzz/fuzz_targets/recording_reader.rs) found that once crashed the
//! reader: each must now give a damage report, no panic and no abort.

use recordings::recording::scan;

#[test]
fn a_chunk_whose_inner_record_claims_an_impossible_length_is_damage() {
    let bytes = include_bytes!("fixtures/fuzz-inner-record-length.mcap");
    let report = scan(bytes, |_| {});
    let damage = report.damage.expect("damage reported");
    assert!(
        damage.contains("truncated") || damage.contains("damaged"),
        "{damage}"
    );
    assert!(
        report.header_json.is_some(),
        "the header before the damage is read"
    );
}

#[test]
fn a_cut_chunk_whose_inner_record_claims_an_enormous_allocation_is_damage() {
    let bytes = include_bytes!("fixtures/fuzz-inner-alloc.mcap");
    let report = scan(bytes, |_| {});
    assert!(report.damage.is_some());
    assert!(!report.is_complete());
}

#[test]
fn a_metadata_string_that_claims_gigabytes_is_damage_not_an_allocation() {
    // 8 kB whose run-header Metadata record has a string length of 2.6 GB: mcap 0.26
    // reserved that much before reading it (libFuzzer: out-of-memory).
    let bytes = include_bytes!("fixtures/fuzz-metadata-string-length.mcap");
    let report = scan(bytes, |_| {});
    let damage = report.damage.expect("damage reported");
    assert!(damage.contains("damaged"), "{damage}");
}
