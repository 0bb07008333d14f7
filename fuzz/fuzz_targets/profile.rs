//! Wheel and rail profiles: any text must be read as a profile or be
//! refused with an error, as a wheel and as a rail.
#![no_main]

use bifur::rail::profile::{Profile, ProfileKind, ProfileOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        for kind in [ProfileKind::Wheel, ProfileKind::Rail] {
            let _ = Profile::from_text(text, kind, &ProfileOptions::default());
        }
    }
});
