//! `testbed-sim view REC.mcap`: the recording as a rich Rerun recording, optionally opened.

use std::path::PathBuf;

use anyhow::bail;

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
    crate::output::refuse_existing([rrd.as_path()], a.overwrite.force)?;
    let s = mcap_to_rrd(&a.recording, &rrd)?;

    if a.spawn {
        spawn_viewer(&rrd)?;
    }
    Ok(format!(
        "{}: {} messages over {:.3} s simulated → {}\n",
        a.recording.display(),
        s.messages,
        s.duration_s,
        rrd.display()
    ))
}
