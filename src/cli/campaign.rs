//! `testbed-sim campaign run | merge`: many testbed runs over axes, soil draws and seeds, on
//! the cores of one machine or sharded over a Slurm job array (docs/campaign.sbatch).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};

use super::run::TESTBED_URDF;
use super::{DbArgs, progress_bar};
use crate::campaign::exec::{MANIFEST, check_complete, run_shard, shard_dir};
use crate::campaign::plots::write_plots;
use crate::campaign::rover::RoverCampaign;
use crate::campaign::table::{Header, Row, csv, read_manifest, write_parquet};
use crate::campaign::{Campaign, Shard};
use crate::identify::online::Online;
use crate::plot::write_chart;

/// Arguments of `campaign`.
#[derive(Debug, clap::Args)]
pub struct CampaignArgs {
    #[command(subcommand)]
    command: CampaignCommand,
}

#[derive(Debug, clap::Subcommand)]
enum CampaignCommand {
    /// Run a campaign, or one shard of it; a run already in the shard's manifest is not redone.
    Run(CampaignRunArgs),
    /// Combine the shards of a campaign (OUT/shard-K-of-N) into one summary in OUT.
    Merge(MergeArgs),
}

/// Arguments of `campaign run`.
#[derive(Debug, clap::Args)]
pub struct CampaignRunArgs {
    /// Campaign file (see campaigns/).
    campaign: PathBuf,
    /// Output directory; default out/campaigns/<name>. A shard writes OUT/shard-K-of-N.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only shard K of N (run r belongs to shard r mod N + 1), e.g. 3/16.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Worker threads; default one per core.
    #[arg(long)]
    threads: Option<usize>,
    /// Print only the summary.
    #[arg(long)]
    quiet: bool,
    /// Start the manifest anew (redo every run) instead of resuming it.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    db: DbArgs,
}

/// Arguments of `campaign merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The campaign's output directory, holding its shard-K-of-N directories.
    dir: PathBuf,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
}

pub(super) fn run(a: &CampaignArgs) -> anyhow::Result<String> {
    match &a.command {
        CampaignCommand::Run(r) => run_campaign(r),
        CampaignCommand::Merge(m) => merge(m),
    }
}

fn run_campaign(a: &CampaignRunArgs) -> anyhow::Result<String> {
    if crate::campaign::rover::is_rover_campaign(&a.campaign)? {
        return run_rover_campaign(a);
    }
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    // A base scenario's [estimator] runs in each of its runs, as under `run`.
    let online = Online {
        soils: &soils,
        vehicles: &vehicles,
    };
    let c = Campaign::load(&a.campaign, &soils, &vehicles, &online)?;
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard::ALL);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out/campaigns").join(&c.name));
    let dir = shard_dir(&out, shard);
    let (threads, pool) = pool(a)?;
    let shard_runs = (0..c.runs()).filter(|&r| shard.holds(r)).count();
    let bar = progress_bar(shard_runs as u64, a.quiet);
    bar.set_message(c.name.clone());
    let start = Instant::now();
    let done = pool.install(|| run_shard(&c, shard, &dir, TESTBED_URDF, a.force, &online, &|| bar.inc(1)))?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let files = write_summary(&done.header, &done.rows, &dir, shard == Shard::ALL)?;
    let stopped = done.rows.iter().filter(|r| r.status != "completed").count();
    Ok(format!(
        "campaign {}: shard {}/{}: {} runs ({} now, {} resumed from {}), {stopped} stopped\n\
         {} runs in {wall:.1} s on {threads} threads ({:.2} runs/s)\nwrote {}\n",
        c.name,
        shard.index,
        shard.count,
        done.rows.len(),
        done.ran,
        done.resumed,
        dir.join(MANIFEST).display(),
        done.ran,
        done.ran as f64 / wall.max(1e-9),
        files
    ))
}

/// The worker threads asked for (default one per core) and their pool.
fn pool(a: &CampaignRunArgs) -> anyhow::Result<(usize, rayon::ThreadPool)> {
    let threads = match a.threads {
        Some(0) => bail!("--threads 0: allowed 1 or more"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    Ok((
        threads,
        rayon::ThreadPoolBuilder::new().num_threads(threads).build()?,
    ))
}

/// A campaign over a rover scenario: every point walked through its drawbar protocol;
/// `summary.csv` one row per point and tether level, `plots/dbp_slip` the curves.
fn run_rover_campaign(a: &CampaignRunArgs) -> anyhow::Result<String> {
    if let Some(s) = &a.shard {
        bail!(
            "--shard {s}: a rover campaign runs whole (shards and resuming are not yet built for rovers): leave --shard out"
        );
    }
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    let c = RoverCampaign::load(&a.campaign, &soils, &vehicles)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out/campaigns").join(&c.name));
    let (summary, plot) = (out.join("summary.csv"), out.join("plots").join("dbp_slip"));
    let png = crate::output::with_ext(&plot, "png");
    crate::output::refuse_existing([summary.as_path(), png.as_path()], a.force)?;
    let (threads, pool) = pool(a)?;
    let bar = progress_bar(c.points.len() as u64, a.quiet);
    bar.set_message(c.name.clone());
    let start = Instant::now();
    let outcomes = pool.install(|| c.run(&|| bar.inc(1)))?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    std::fs::create_dir_all(out.join("plots"))
        .with_context(|| format!("creating {}/plots", out.display()))?;
    crate::output::write(&summary, c.csv(&outcomes))?;
    write_chart(&c.chart(&outcomes), &plot)?;
    Ok(format!(
        "campaign {}: {} rover points walked in {wall:.1} s on {threads} threads\n{}wrote {}, {}.png, .svg\n",
        c.name,
        c.points.len(),
        c.table(&outcomes),
        summary.display(),
        plot.display()
    ))
}

/// Writes `summary.csv` and `summary.parquet` in `dir`, and with `plots` the charts in
/// `dir/plots`; returns what it wrote, for the summary line.
fn write_summary(header: &Header, rows: &[Row], dir: &Path, plots: bool) -> anyhow::Result<String> {
    crate::output::write(&dir.join("summary.csv"), csv(header, rows))?;
    write_parquet(&dir.join("summary.parquet"), header, rows)?;
    let mut wrote = format!("{}/summary.csv, summary.parquet", dir.display());
    if plots {
        let charts = write_plots(header, rows, &dir.join("plots"))?;
        wrote.push_str(&format!(", {} charts in {}/plots", charts.len(), dir.display()));
    }
    Ok(wrote)
}

fn merge(a: &MergeArgs) -> anyhow::Result<String> {
    let shards = shard_dirs(&a.dir)?;
    let outputs = [a.dir.join("summary.csv"), a.dir.join("summary.parquet")];
    crate::output::refuse_existing(outputs.iter().map(PathBuf::as_path), a.overwrite.force)?;
    let mut header: Option<Header> = None;
    let mut rows = Vec::new();
    for (shard, dir) in &shards {
        let file = dir.join(MANIFEST);
        let (h, r) = read_manifest(&file, Some(*shard))?;
        if h.shard != [shard.index, shard.count] {
            bail!(
                "{}: its header is of shard {}/{}, not of its directory's",
                file.display(),
                h.shard[0],
                h.shard[1]
            );
        }
        if let Some(first) = &header
            && !first.same_campaign(&h)
        {
            bail!(
                "{}: of campaign '{}' (digest {}), not of the first shard's '{}' (digest {})",
                file.display(),
                h.campaign,
                h.digest,
                first.campaign,
                first.digest
            );
        }
        let mut r = r;
        r.sort_by_key(|row| row.run);
        check_complete(&h, *shard, &r, &file)?;
        rows.extend(r);
        header.get_or_insert(h);
    }
    let mut header = header.context("no shards")?;
    header.shard = [1, 1];
    rows.sort_by_key(|r| r.run);
    check_complete(&header, Shard::ALL, &rows, &a.dir)?;
    let files = write_summary(&header, &rows, &a.dir, true)?;
    Ok(format!(
        "campaign {}: merged {} shards, {} runs\nwrote {files}\n",
        header.campaign,
        shards.len(),
        rows.len()
    ))
}

/// The shard directories under `dir`, all N of one count, in order.
fn shard_dirs(dir: &Path) -> anyhow::Result<Vec<(Shard, PathBuf)>> {
    let entries = std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    let mut found = Vec::new();
    for e in entries {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix("shard-").filter(|_| e.path().is_dir()) else {
            continue;
        };
        let shard =
            Shard::parse(&rest.replace("-of-", "/")).with_context(|| format!("{}", e.path().display()))?;
        // One directory per shard, under the name `campaign run` gives it (a copy such as
        // shard-01-of-3 would merge its rows twice).
        if shard_dir(dir, shard) != e.path() {
            bail!(
                "{}: not a shard directory of `campaign run` (its shard {}/{} is {}): remove it",
                e.path().display(),
                shard.index,
                shard.count,
                shard_dir(dir, shard).display()
            );
        }
        found.push((shard, e.path()));
    }
    found.sort_by_key(|(s, _)| (s.count, s.index));
    let Some(count) = found.first().map(|(s, _)| s.count) else {
        bail!(
            "{} holds no shard-K-of-N directories (from `campaign run --shard K/N --out {}`)",
            dir.display(),
            dir.display()
        );
    };
    if found.iter().any(|(s, _)| s.count != count) {
        bail!(
            "{} holds shards of different counts N: merge one partition",
            dir.display()
        );
    }
    let have: Vec<usize> = found.iter().map(|(s, _)| s.index).collect();
    if let Some(k) = (1..=count).find(|k| !have.contains(k)) {
        bail!(
            "{}: shard {k}/{count} is missing: run it (campaign run --shard {k}/{count}) before merging",
            dir.display()
        );
    }
    Ok(found)
}
