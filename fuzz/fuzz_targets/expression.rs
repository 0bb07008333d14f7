//! Expressions: any text must parse or be refused with an error (the
//! depth and nesting bounds of `bifur::expr::parse` keep deep input from
//! overflowing the stack).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = bifur::expr::parse::parse(text);
    }
});
