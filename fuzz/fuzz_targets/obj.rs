//! The OBJ path through tobj (our pre-scan, tobj's parser, the mesh checks): any
//! bytes load or are a clear error. The reader takes a file, so each input is
//! written to one in the fuzzer's temporary directory.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("fuzz-obj-{}.obj", std::process::id()));
    if std::fs::write(&path, data).is_ok() {
        let _ = common::scene::model_scene::load(&path, &mut Vec::new());
    }
});
