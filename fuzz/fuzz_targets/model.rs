//! `cargo fuzz run model`: bytes through the model reader and validation, or the q-table
//! reader (the first byte selects), with the contract asserted by
//! `pneuflutter::model::fuzz::fuzz_input`. The same function runs on stable Rust in
//! `tests/fuzz_model.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = pneuflutter::model::fuzz::fuzz_input(data);
});
