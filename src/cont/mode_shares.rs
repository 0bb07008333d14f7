//! Which parts of a system move in a mode: the share of each group of
//! states (the name before the first `.`, e.g. a body of a vehicle: `ws1`
//! for `ws1.y`, `ws1.psi`) in an eigenvector. Velocity states (names
//! ending in `_dot`) are left out, so a share compares displacements only;
//! lengths [m] and angles [rad] are summed as they are, which weighs an
//! angle as the motion it causes one metre from the axis.

/// The shares (summing to 1, largest first) of each state group in the
/// complex vector `re + i im`, over the states named `names`. Empty when
/// the vector has no displacement part.
pub fn mode_shares(names: &[String], re: &[f64], im: &[f64]) -> Vec<(String, f64)> {
    let mut shares: Vec<(String, f64)> = Vec::new();
    for ((name, a), b) in names.iter().zip(re).zip(im) {
        if name.ends_with("_dot") {
            continue;
        }
        let group = name.split('.').next().unwrap_or(name);
        let size = a * a + b * b;
        match shares.iter_mut().find(|(g, _)| g == group) {
            Some((_, s)) => *s += size,
            None => shares.push((group.to_string(), size)),
        }
    }
    let total: f64 = shares.iter().map(|(_, s)| s).sum();
    if total <= 0.0 || !total.is_finite() {
        return Vec::new();
    }
    for (_, s) in &mut shares {
        *s /= total;
    }
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    shares
}

/// The shares of at least `floor` as text: `kerf 41 %, ws1 38 %`.
pub fn describe_shares(shares: &[(String, f64)], floor: f64) -> String {
    shares
        .iter()
        .filter(|(_, s)| *s >= floor)
        .map(|(g, s)| format!("{g} {:.0} %", 100.0 * s))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_group_by_the_name_before_the_dot_and_leave_out_velocities() {
        let names: Vec<String> = ["a.y", "a.y_dot", "a.psi", "b.y", "b.y_dot", "w"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        // |a|² = 3² + 4² (y and psi), |b|² = 0 + 5²·0 + ..., w = 0.
        let re = [3.0, 100.0, 0.0, 0.0, 100.0, 0.0];
        let im = [0.0, 100.0, 4.0, 5.0, 100.0, 0.0];
        let shares = mode_shares(&names, &re, &im);
        assert_eq!(shares[0].0, "a");
        assert!((shares[0].1 - 0.5).abs() < 1e-15);
        assert_eq!(shares[1].0, "b");
        assert!((shares[1].1 - 0.5).abs() < 1e-15);
        assert_eq!(shares[2], ("w".to_string(), 0.0));
        assert_eq!(describe_shares(&shares, 0.05), "a 50 %, b 50 %");
        assert!(mode_shares(&names[..2], &re[..2], &[0.0; 2]).len() == 1);
        assert!(mode_shares(&names[1..2], &re[1..2], &im[1..2]).is_empty());
    }
}
