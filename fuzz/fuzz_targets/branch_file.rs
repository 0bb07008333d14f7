//! Branch files: any bytes must be read as a branch or be refused with an
//! error naming the file; a branch that reads must answer for its special
//! points.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("bifur-fuzz-branch-{}.json", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    if let Ok(branch) = bifur::io::branch::read_branch(&path) {
        let _ = branch.special("HB1", &path);
    }
});
