//! SMF mesh reader: any text loads or is a clear error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = common::scene::smf::parse(&text, std::path::Path::new("fuzz.smf"), &mut Vec::new());
});
