//! `testbed-sim view REC.mcap`: the recording as a rich Rerun recording, optionally opened;
//! `testbed-sim recover IN OUT`: a finished copy of a truncated recording.

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::sim::replay::Replay;
use crate::viewer::mcap_to_rrd;

/// Arguments of `view`.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// A recording written by `testbed-sim run`.
    recording: PathBuf,
    /// Rerun file to write; default: the recording's name with .rrd.
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Open the result in a Rerun viewer (the `rerun` command of rerun-sdk 0.36).
    #[arg(long)]
    spawn: bool,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
}

/// Opens `rrd` in the `rerun` viewer on the PATH, or says how to get one.
pub(crate) fn spawn_viewer(rrd: &std::path::Path) -> anyhow::Result<()> {
    match std::process::Command::new("rerun").arg(rrd).spawn() {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
            "no Rerun viewer on the PATH: install one with `pip install \"rerun-sdk==0.36.*\"` (it ships the `rerun` command), then run `rerun {}`",
            rrd.display()
        ),
        Err(e) => bail!("starting the Rerun viewer: {e}"),
    }
}

pub(super) fn run(a: &ViewArgs) -> anyhow::Result<String> {
    let rrd = a.rrd.clone().unwrap_or_else(|| a.recording.with_extension("rrd"));
    crate::output::refuse_overwriting_input(&rrd, &a.recording)?;
    crate::output::refuse_existing([rrd.as_path()], a.overwrite.force)?;
    let s = mcap_to_rrd(&a.recording, &rrd)?;
    if a.spawn {
        spawn_viewer(&rrd)?;
    }
    let note = s.recovered.map(|n| format!("  {n}\n")).unwrap_or_default();
    Ok(format!(
        "{}: {} messages over {:.3} s simulated → {}\n{note}",
        a.recording.display(),
        s.messages,
        s.duration_s,
        rrd.display()
    ))
}

/// Arguments of `recover`.
#[derive(Debug, Clone, clap::Args)]
pub struct RecoverArgs {
    /// A recording, finished or truncated (a killed run's `name.partial.mcap`).
    recording: PathBuf,
    /// The finished copy to write.
    out: PathBuf,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
}

/// `recover IN OUT`: a finished copy (summary, indexes, footer) of what `IN` holds: its
/// attachments, metadata and every message up to its last complete chunk.
pub(super) fn recover(a: &RecoverArgs) -> anyhow::Result<String> {
    crate::output::refuse_existing([a.out.as_path()], a.overwrite.force)?;
    let bytes = std::fs::read(&a.recording).with_context(|| format!("reading {}", a.recording.display()))?;
    let replay = Replay::read(&bytes, &a.recording)?;
    // `recover x.partial.mcap x.mcap` must not write over its own input.
    let mut partial = crate::output::partial_path(&a.out);
    let same = |p: &std::path::Path| std::fs::canonicalize(p).ok();
    if partial == a.recording || (partial.exists() && same(&partial) == same(&a.recording)) {
        partial.set_extension("recover.mcap");
    }

    let write = || -> anyhow::Result<()> {
        let file = std::fs::File::create(&partial)?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("ros2")
            .create(std::io::BufWriter::new(file))?;
        for att in &replay.attachments {
            w.attach(att)?;
        }
        for (name, pairs) in &replay.metadata {
            let md = mcap::records::Metadata {
                name: name.clone(),
                metadata: pairs.clone(),
            };
            w.write_metadata(&md)?;
        }
        for m in replay.messages() {
            w.write(&m?)?;
        }
        w.finish()?;
        std::io::Write::flush(&mut w.into_inner())?;
        Ok(())
    };
    crate::output::write_via(&partial, &a.out, write)?;
    let what = replay
        .recovered_note()
        .unwrap_or_else(|| "a finished recording, copied".into());
    Ok(format!(
        "{} → {}: {} messages over {:.3} s simulated ({what})\n",
        a.recording.display(),
        a.out.display(),
        replay.message_count,
        replay.duration_s()
    ))
}
