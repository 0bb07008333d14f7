//! Reading input files: bounded in size, and remembered, so that no output
//! of the same run can overwrite one of them.
//!
//! Every text file bifur reads (problem files, profiles, Δr tables, branch
//! and series files, plot inputs) goes through [`read_text`]. The size is
//! checked before and while reading, so an enormous or endless input (a
//! device, a pipe) ends with a message instead of filling the memory. The
//! outputs ([`crate::io::partial`], [`crate::io::stream`]) refuse a target
//! that is an input read by this process.

use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The largest problem or profile file read [bytes]: 64 MiB, far above the
/// largest realistic description (a measured profile has ~10^4 points).
pub const DESCRIPTION_LIMIT: u64 = 64 << 20;

/// The largest data file read (result files, time series) [bytes]: 1 GiB.
pub const DATA_LIMIT: u64 = 1 << 30;

static INPUTS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The text of `path`, at most `limit` bytes, remembered as an input.
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    let file = std::fs::File::open(path)?;
    let too_large = || {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "the file is larger than bifur reads ({} MiB); is it the right file?",
                limit >> 20
            ),
        )
    };
    if file
        .metadata()
        .is_ok_and(|m| m.is_file() && m.len() > limit)
    {
        return Err(too_large());
    }
    let mut text = String::new();
    file.take(limit + 1).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(too_large());
    }
    if let Ok(canonical) = path.canonicalize() {
        if let Ok(mut inputs) = INPUTS.lock() {
            if !inputs.contains(&canonical) {
                inputs.push(canonical);
            }
        }
    }
    Ok(text)
}

/// An error when `target` is a file this process read as an input.
pub fn refuse_input(target: &Path) -> io::Result<()> {
    let Ok(canonical) = target.canonicalize() else {
        return Ok(()); // does not exist yet: not an input
    };
    let is_input = INPUTS
        .lock()
        .map(|inputs| inputs.contains(&canonical))
        .unwrap_or(false);
    if is_input {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "refusing to write {}: it is an input of this run; choose another -o",
                target.display()
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_input_is_refused_by_its_size() {
        let error = read_text(Path::new("/dev/zero"), 1 << 10).unwrap_err();
        assert!(
            error.to_string().contains("larger than bifur reads"),
            "{error}"
        );
    }

    #[test]
    fn an_input_cannot_be_an_output() {
        let dir = std::env::temp_dir().join(format!("bifur-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("problem.json");
        std::fs::write(&path, "{}").unwrap();
        refuse_input(&path).unwrap();
        assert_eq!(read_text(&path, DESCRIPTION_LIMIT).unwrap(), "{}");
        let error = refuse_input(&dir.join(".").join("problem.json")).unwrap_err();
        assert!(
            error.to_string().contains("is an input of this run"),
            "{error}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
