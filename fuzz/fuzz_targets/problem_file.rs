//! Problem files (ODE models and railway vehicles): any text must load or
//! be refused with an error; a problem that loads must evaluate its
//! right-hand side (and, up to 64 states, its Jacobian) at its initial
//! state without a panic.
#![no_main]

use bifur::models::problem_from_text;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Relative data files (profiles) resolve beside the bundled problems.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../problems/fuzz.json");
    if let Ok(problem) = problem_from_text(text, &path) {
        let system = problem.system.as_ref();
        let n = system.dimension();
        let mut rates = vec![0.0; n];
        system.rhs(0.0, &problem.initial_state, &problem.parameters, &mut rates);
        // The Jacobian only of small systems: a beam-track vehicle's
        // (1425 states, differenced) would take minutes per input.
        if n > 64 {
            return;
        }
        let mut jacobian = bifur::linalg::from_row_major(n, n, &vec![0.0; n * n]);
        system.jacobian(
            0.0,
            &problem.initial_state,
            &problem.parameters,
            jacobian.as_mut(),
        );
    }
});
