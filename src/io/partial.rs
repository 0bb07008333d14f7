//! Output files that replace their target only when they are done.
//!
//! A run writes to `NAME.partial.EXT` beside its target `NAME.EXT` (the
//! extension kept, so formats chosen by extension still work) and renames
//! it onto the target when it finishes, also when it stops early with an
//! incomplete result. A run that fails on the way, or is killed, leaves
//! the target as it was: an existing good file is never replaced by a
//! broken one. What a failed long run had written stays in the partial
//! file (valid JSON for record files), where `--resume` can pick it up.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The partial file written in place of `target`: `dir/NAME.partial.EXT`.
pub fn partial_path(target: &Path) -> PathBuf {
    let stem = target
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match target.extension() {
        Some(ext) => format!("{stem}.partial.{}", ext.to_string_lossy()),
        None => format!("{stem}.partial"),
    };
    target.with_file_name(name)
}

/// The partial file to write for `target`, after refusing a target that is
/// one of this run's inputs ([`crate::io::input::refuse_input`]): the one
/// way every output begins.
pub fn begin(target: &Path) -> io::Result<PathBuf> {
    crate::io::input::refuse_input(target)?;
    Ok(partial_path(target))
}

/// Rename the finished `partial` file onto `target`.
pub fn commit(partial: &Path, target: &Path) -> io::Result<()> {
    std::fs::rename(partial, target).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!(
                "could not move the finished {} onto {}: {e}",
                partial.display(),
                target.display()
            ),
        )
    })
}

/// A whole file written at once (tables, figures' data): created as the
/// partial file, renamed onto the target by [`PartialFile::commit`], and
/// removed if dropped before, so nothing half-written remains.
pub struct PartialFile {
    writer: io::BufWriter<File>,
    partial: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl PartialFile {
    /// Start writing `target` (through its partial file).
    pub fn create(target: &Path) -> io::Result<Self> {
        let partial = begin(target)?;
        let file = File::create(&partial)?;
        Ok(Self {
            writer: io::BufWriter::new(file),
            partial,
            target: target.to_path_buf(),
            committed: false,
        })
    }

    /// Flush and move the file onto its target.
    pub fn commit(mut self) -> io::Result<()> {
        self.writer.flush()?;
        commit(&self.partial, &self.target)?;
        self.committed = true;
        Ok(())
    }
}

impl Write for PartialFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

impl Drop for PartialFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

/// Write `target` through a partial file with `write`, renamed when
/// `write` succeeds and removed when it fails.
pub fn write_file<E: From<io::Error>>(
    target: &Path,
    write: impl FnOnce(&mut PartialFile) -> Result<(), E>,
) -> Result<(), E> {
    let mut file = PartialFile::create(target)?;
    write(&mut file)?;
    file.commit()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_partial_file_keeps_the_extension() {
        assert_eq!(
            partial_path(Path::new("out/po.json")),
            PathBuf::from("out/po.partial.json")
        );
        assert_eq!(
            partial_path(Path::new("fig.png")),
            PathBuf::from("fig.partial.png")
        );
        assert_eq!(
            partial_path(Path::new("table")),
            PathBuf::from("table.partial")
        );
    }

    #[test]
    fn a_failed_write_leaves_the_target_untouched() {
        let dir = std::env::temp_dir().join(format!("bifur-partial-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("table.csv");
        std::fs::write(&target, "good\n").unwrap();
        let failed: Result<(), io::Error> = write_file(&target, |file| {
            writeln!(file, "half")?;
            Err(io::Error::other("the computation failed"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "good\n");
        assert!(!partial_path(&target).exists());
        write_file::<io::Error>(&target, |file| writeln!(file, "new")).unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
