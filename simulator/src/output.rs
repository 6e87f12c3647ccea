//! Every output file — recordings, reports, figures, CSV and JSON — is written under a
//! temporary name in its own directory (`name.partial.ext`, so that writers that go by the
//! extension still do) and renamed onto its final name once complete: a crash, a kill or a
//! full disk never leaves a half file under the final name (power loss can: nothing is
//! fsynced before the rename). A killed run's recording keeps its temporary name (`view` and
//! `recover` read what it holds); other writers remove theirs when they fail.
//!
//! One overwrite policy for every command: an output that exists already is refused unless
//! the command is given `--force`.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// The temporary name of `path`: `dir/stem.partial.ext` (`dir/name.partial` without an
/// extension).
pub fn partial_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!("{stem}.partial.{}", ext.to_string_lossy()),
        None => format!("{stem}.partial"),
    };
    path.with_file_name(name)
}

/// `stem` with `.ext` appended: not `Path::with_extension`, which would take a name's own dot
/// (`hexapod-11.5kg`) for an extension and replace what follows it.
pub fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.file_name().unwrap_or_default().to_os_string();
    name.push(".");
    name.push(ext);
    stem.with_file_name(name)
}

/// Renames the complete `partial` onto `path`.
pub fn commit(partial: &Path, path: &Path) -> anyhow::Result<()> {
    std::fs::rename(partial, path)
        .with_context(|| format!("renaming {} onto {}", partial.display(), path.display()))
}

/// Writes `bytes` to `path` through its temporary name; on failure the temporary file is
/// removed and the error names `path` and the cause.
pub fn write(path: &Path, bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    let partial = partial_path(path);
    if let Err(e) = std::fs::write(&partial, bytes) {
        let _ = std::fs::remove_file(&partial);
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    commit(&partial, path)
}

/// Runs `write` on `partial` (the temporary name of `path`) and renames it onto `path`; if
/// `write` fails the temporary file is removed and the error names `path`.
pub fn write_via<T>(
    partial: &Path,
    path: &Path,
    write: impl FnOnce() -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    match write() {
        Ok(v) => commit(partial, path).map(|_| v),
        Err(e) => {
            let _ = std::fs::remove_file(partial);
            Err(e).with_context(|| format!("writing {}", path.display()))
        }
    }
}

/// Creates `path`'s directory and writes `path` through its temporary name with `rows`
/// (buffered), as [`write_via`] does.
pub fn write_file<T>(
    path: &Path,
    rows: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let partial = partial_path(path);
    write_via(&partial, path, || {
        let file =
            std::fs::File::create(&partial).with_context(|| format!("creating {}", partial.display()))?;
        let mut w = std::io::BufWriter::new(file);
        let v = rows(&mut w)?;
        std::io::Write::flush(&mut w)?;
        Ok(v)
    })
}

/// Refuses an output whose temporary name (or the output itself) is the file `input`, which
/// writing it would destroy (`view x.partial.mcap --rrd x.mcap` writes `x.partial.mcap`).
pub fn refuse_overwriting_input(out: &Path, input: &Path) -> anyhow::Result<()> {
    let same = |p: &Path| std::fs::canonicalize(p).ok();
    let input_id = same(input);
    for p in [out.to_path_buf(), partial_path(out)] {
        if p == input || (input_id.is_some() && same(&p) == input_id) {
            anyhow::bail!(
                "writing {} would overwrite the input {}: choose another output name",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Refuses outputs that exist already unless `force`, naming the first.
pub fn refuse_existing<'a>(paths: impl IntoIterator<Item = &'a Path>, force: bool) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    match paths.into_iter().find(|p| p.exists()) {
        Some(p) => anyhow::bail!("{} exists: pass --force to overwrite it", p.display()),
        None => Ok(()),
    }
}

/// Refuses an output directory that holds files already unless `force`.
pub fn refuse_nonempty_dir(dir: &Path, force: bool) -> anyhow::Result<()> {
    let used = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    if used && !force {
        anyhow::bail!(
            "{} holds files already: pass --force to overwrite them",
            dir.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    // The temporary name keeps the directory and the extension; a write lands whole under the
    // final name and leaves no temporary file; an existing output is refused without force.
    #[test]
    fn outputs_appear_whole_under_their_final_name() {
        assert_eq!(
            partial_path(Path::new("out/run.mcap")),
            Path::new("out/run.partial.mcap")
        );
        assert_eq!(partial_path(Path::new("a/b")), Path::new("a/b.partial"));
        let stem = Path::new("out/sweep-lptpt-hexapod-11.5kg-slip");
        assert_eq!(
            with_ext(stem, "csv"),
            Path::new("out/sweep-lptpt-hexapod-11.5kg-slip.csv")
        );

        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.csv");
        write(&p, "a,b\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "a,b\n");
        assert!(!partial_path(&p).exists());
        let err = refuse_existing([p.as_path()], false).unwrap_err().to_string();
        assert!(err.contains("x.csv exists: pass --force"), "{err}");
        assert!(refuse_existing([p.as_path()], true).is_ok());
        assert!(refuse_nonempty_dir(dir.path(), false).is_err());
        assert!(refuse_nonempty_dir(&dir.path().join("new"), false).is_ok());
        let missing = dir.path().join("no/such/dir/y.csv");
        let err = format!("{:#}", write(&missing, "z").unwrap_err());
        assert!(err.contains("writing") && err.contains("y.csv"), "{err}");
    }
}
