//! One summary row per run, its columns, and the files that hold the rows: the manifest
//! (JSON lines appended as runs finish, what a resumed or merged shard reads), the CSV and the
//! Parquet. The CSV and Parquet are written from the manifest's rows sorted by run, so one
//! campaign run whole or in shards and merged gives the same files.

use std::io::Write;
use std::path::Path;
use std::sync::{Arc, Mutex};

use anyhow::{Context, bail};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};

use super::shard::Shard;
use crate::report::csv_text;

/// The measured and predicted columns of a row, in order, with what each holds (SI; the
/// name carries the unit). Empty (null) where a run has no value.
#[rustfmt::skip]
pub const OUTPUTS: &[(&str, &str)] = &[
    ("slip_set", "the driven carriage's slip set-point (an input); empty for free and braked runs"),
    ("slip", "slip 1 − V/Vt over the stroke window from the sensors (encoder V, motion-capture Vt)"),
    ("slip_soil", "mean slip while the foot was in the soil during the pushes (ground truth)"),
    ("sinkage_m", "sinkage over the stroke window (motion capture)"),
    ("max_sinkage_m", "largest sinkage of the run (ground truth)"),
    ("normal_n", "normal load on the foot over the window (F/T sensor + the foot's weight)"),
    ("force_x_n", "the force on the foot along the rails over the window (F/T sensor: the soil's, and on a tilted bin the foot's weight along the slope)"),
    ("peak_horizontal_n", "largest |horizontal soil force| on the foot in the run (ground truth)"),
    ("load_cell_pull_n", "the carriage's load cell over the window as the leg's pull on the carriage: minus the brake's or drive's force on it"),
    ("carriage_travel_m", "carriage travel over the run"),
    ("lptpt_slip", "the slip LPTPT is evaluated at: the window's, clamped to [0, 1]"),
    ("lptpt_force_n", "LPTPT's soil force per leg Ho + Fd + Fa + Ff at lptpt_slip and the window's sinkage and load"),
    ("lptpt_shear_ho_n", "LPTPT's shear thrust Ho at that state"),
    ("lptpt_draught_fd_n", "LPTPT's draught Fd at that state"),
    ("lptpt_active_fa_n", "LPTPT's active force Fa at that state"),
    ("lptpt_friction_ff_n", "LPTPT's side friction Ff at that state"),
    ("lptpt_sinkage_m", "LPTPT's Bekker + Lyasko slip sinkage at the window's load and lptpt_slip"),
    ("soil_cohesion_pa", "the run's soil: cohesion c"),
    ("soil_friction_angle_deg", "friction angle φ"),
    ("soil_bulk_density_kg_m3", "bulk density ρ"),
    ("soil_kc", "Bekker k_c [N/m^(n+1)]"),
    ("soil_kphi", "Bekker k_φ [N/m^(n+2)]"),
    ("soil_n", "Bekker n"),
    ("soil_shear_modulus_k_m", "Janosi–Hanamoto K on its reference plate"),
    ("soil_k_ref_plate_area_m2", "the area of that plate"),
    ("soil_tool_friction_deg", "soil–leg friction angle δ"),
    ("soil_adhesion_pa", "soil–leg adhesion c_a"),
];

/// The index of output `name` in [`OUTPUTS`].
pub fn output(name: &str) -> usize {
    OUTPUTS
        .iter()
        .position(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("{name} is not a campaign output column"))
}

/// An axis value in a row: a number or text.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Cell {
    /// A number.
    Number(f64),
    /// Text (ids, true/false).
    Text(String),
}

impl Cell {
    /// The cell of a campaign axis value.
    pub fn of(v: &toml::Value) -> Cell {
        match v {
            toml::Value::Float(x) => Cell::Number(*x),
            toml::Value::Integer(i) => Cell::Number(*i as f64),
            toml::Value::String(s) => Cell::Text(s.clone()),
            other => Cell::Text(other.to_string()),
        }
    }
    /// The number, if it is one.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Cell::Number(x) => Some(*x),
            Cell::Text(_) => None,
        }
    }
}

/// One run's summary. No wall-clock time: a row depends only on the campaign and the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The run's index in the campaign.
    pub run: u64,
    /// Its point.
    pub point: u64,
    /// Its noise seed.
    pub seed: u64,
    /// Its value on each axis.
    pub axes: Vec<Cell>,
    /// The soil: its id, or the class of a Monte-Carlo draw.
    pub soil: String,
    /// The draw's index, for a `[soil_class]` campaign.
    pub soil_draw: Option<u64>,
    /// The carriage mode after release: free, driven or braked.
    pub mode: String,
    /// `completed`, or `stopped` (the run failed; `reason` says why).
    pub status: String,
    /// Why a run stopped, or why a completed run has no stroke window; empty otherwise.
    pub reason: String,
    /// The [`OUTPUTS`], in order (None: no value).
    pub outputs: Vec<Option<f64>>,
}

/// What a manifest, CSV and Parquet describe: the first line of a manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The campaign's name.
    pub campaign: String,
    /// The digest of its campaign and base files.
    pub digest: String,
    /// The shard (K, N) this manifest holds.
    pub shard: [usize; 2],
    /// The runs of the whole campaign.
    pub runs: usize,
    /// The axes: key, and whether its values are numbers.
    pub axes: Vec<(String, bool)>,
}

impl Header {
    /// The same campaign as `other`, whatever the shard.
    pub fn same_campaign(&self, other: &Header) -> bool {
        (&self.campaign, &self.digest, self.runs, &self.axes)
            == (&other.campaign, &other.digest, other.runs, &other.axes)
    }
}

/// A manifest being appended to, one finished run per line (flushed as it comes, so a killed
/// shard loses only its runs in flight). It holds an exclusive lock on `manifest.lock` beside
/// it (released by the kernel when the process ends, however it ends): a second run on the
/// same directory is refused instead of racing it.
pub struct Manifest {
    file: Mutex<std::fs::File>,
    _lock: std::fs::File,
}

impl Manifest {
    /// Opens `path` for `header`: an existing manifest of the same campaign and shard is
    /// continued (its rows are returned), one of another is refused; `fresh` starts anew.
    pub fn open(path: &Path, header: &Header, fresh: bool) -> anyhow::Result<(Manifest, Vec<Row>)> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let lock = lock(&path.with_file_name("manifest.lock"))?;
        let rows = if path.exists() && !fresh {
            let (found, rows) = read_manifest(path, None)?;
            if found != *header {
                bail!(
                    "{} is the manifest of campaign '{}' (digest {}, shard {}/{}), not of this one ('{}', digest {}, shard {}/{}): give another --out, or --force to start over",
                    path.display(),
                    found.campaign,
                    found.digest,
                    found.shard[0],
                    found.shard[1],
                    header.campaign,
                    header.digest,
                    header.shard[0],
                    header.shard[1]
                );
            }
            rows
        } else {
            Vec::new()
        };
        // Rewritten whole (a line torn by a kill dropped), so appends start clean.
        let mut text = serde_json::to_string(header)? + "\n";
        for r in &rows {
            text += &(serde_json::to_string(r)? + "\n");
        }
        crate::output::write(path, text)?;
        let file = std::fs::OpenOptions::new().append(true).open(path)?;
        Ok((
            Manifest {
                file: Mutex::new(file),
                _lock: lock,
            },
            rows,
        ))
    }

    /// Appends one finished run.
    pub fn append(&self, row: &Row) -> anyhow::Result<()> {
        let line = serde_json::to_string(row)? + "\n";
        let mut f = self
            .file
            .lock()
            .map_err(|_| anyhow::anyhow!("a campaign worker panicked"))?;
        f.write_all(line.as_bytes())?;
        f.flush()?;
        Ok(())
    }
}

/// An exclusive advisory lock on `path` (created if needed), or an error if another process
/// holds it.
fn lock(path: &Path) -> anyhow::Result<std::fs::File> {
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .with_context(|| format!("creating {}", path.display()))?;
    match rustix::fs::flock(&file, rustix::fs::FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(file),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => bail!(
            "{} is held by another campaign run on this directory: wait for it to finish, or stop it",
            path.display()
        ),
        // E.g. a cluster filesystem mounted without locks (ENOLCK, ENOSYS).
        Err(e) => bail!(
            "cannot lock {} ({e}): this filesystem has no file locks; give --out a local or lock-capable directory",
            path.display()
        ),
    }
}

/// Reads a manifest: its header and rows. A last line cut short by a kill (also inside a
/// multi-byte character) is dropped, so that run is redone; a row given twice alike is kept
/// once. Any other unreadable line, a row of another shard (`shard`, or the header's), a run
/// out of range or of the wrong width, or two different rows of one run, is an error naming
/// the line.
pub fn read_manifest(path: &Path, shard: Option<Shard>) -> anyhow::Result<(Header, Vec<Row>)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1);
    let text = std::str::from_utf8(&bytes[..whole])
        .with_context(|| format!("{}: not UTF-8 text", path.display()))?;
    let mut lines = text.lines().enumerate();
    let (_, first) = lines
        .next()
        .with_context(|| format!("{}: empty manifest", path.display()))?;
    let header: Header = serde_json::from_str(first)
        .with_context(|| format!("{}:1: not a campaign manifest header", path.display()))?;
    let shard = shard.unwrap_or(Shard {
        index: header.shard[0],
        count: header.shard[1],
    });
    let mut rows: Vec<Row> = Vec::new();
    let mut seen: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for (k, line) in lines {
        let at = || format!("{}:{}", path.display(), k + 1);
        let row: Row = serde_json::from_str(line).with_context(at)?;
        let run = row.run as usize;
        if run >= header.runs
            || !shard.holds(run)
            || row.axes.len() != header.axes.len()
            || row.outputs.len() != OUTPUTS.len()
        {
            bail!(
                "{}: run {run} is not a row of shard {}/{} of this campaign ({} runs, {} axes, {} outputs): run the shard with --force to start over",
                at(),
                shard.index,
                shard.count,
                header.runs,
                header.axes.len(),
                OUTPUTS.len()
            );
        }
        match seen.get(&row.run) {
            Some(&i) if rows[i] == row => {}
            Some(_) => bail!(
                "{}: run {run} is in the manifest twice, differently: run the shard with --force to start over",
                at()
            ),
            None => {
                seen.insert(row.run, rows.len());
                rows.push(row);
            }
        }
    }
    Ok((header, rows))
}

/// The column names of a summary: run, point, seed, the axes, soil, soil_draw, mode, status,
/// reason, the outputs.
pub fn column_names(header: &Header) -> Vec<String> {
    let head = ["run", "point", "seed"].map(String::from);
    let mid = ["soil", "soil_draw", "mode", "status", "reason"].map(String::from);
    let outs = OUTPUTS.iter().map(|(n, _)| n.to_string());
    head.into_iter()
        .chain(header.axes.iter().map(|(k, _)| k.clone()))
        .chain(mid)
        .chain(outs)
        .collect()
}

/// The summary as CSV text: numbers as Rust prints them (shortest round trip), nulls empty.
pub fn csv(header: &Header, rows: &[Row]) -> String {
    let mut out = column_names(header)
        .iter()
        .map(|c| csv_text(c))
        .collect::<Vec<_>>()
        .join(",")
        + "\n";
    let num = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for r in rows {
        let mut cells = vec![r.run.to_string(), r.point.to_string(), r.seed.to_string()];
        cells.extend(r.axes.iter().map(|c| match c {
            Cell::Number(x) => x.to_string(),
            Cell::Text(s) => csv_text(s),
        }));
        cells.push(csv_text(&r.soil));
        cells.push(r.soil_draw.map_or(String::new(), |d| d.to_string()));
        cells.extend([&r.mode, &r.status, &r.reason].map(|s| csv_text(s)));
        cells.extend(r.outputs.iter().map(|v| num(*v)));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The summary as one Arrow record batch (the Parquet file's table).
pub fn record_batch(header: &Header, rows: &[Row]) -> anyhow::Result<RecordBatch> {
    let names = column_names(header);
    let u64s =
        |f: &dyn Fn(&Row) -> u64| Arc::new(UInt64Array::from_iter_values(rows.iter().map(f))) as ArrayRef;
    let text =
        |f: &dyn Fn(&Row) -> String| Arc::new(StringArray::from_iter_values(rows.iter().map(f))) as ArrayRef;
    let mut columns = vec![u64s(&|r| r.run), u64s(&|r| r.point), u64s(&|r| r.seed)];
    for (k, (_, numeric)) in header.axes.iter().enumerate() {
        let cell = |r: &Row| r.axes.get(k).cloned();
        columns.push(if *numeric {
            Arc::new(Float64Array::from_iter(rows.iter().map(|r| match cell(r) {
                Some(Cell::Number(x)) => Some(x),
                _ => None,
            })))
        } else {
            text(&|r| match cell(r) {
                Some(Cell::Text(s)) => s,
                Some(Cell::Number(x)) => x.to_string(),
                None => String::new(),
            })
        });
    }
    columns.push(text(&|r| r.soil.clone()));
    columns.push(Arc::new(UInt64Array::from_iter(rows.iter().map(|r| r.soil_draw))));
    columns.extend([
        text(&|r| r.mode.clone()),
        text(&|r| r.status.clone()),
        text(&|r| r.reason.clone()),
    ]);
    for k in 0..OUTPUTS.len() {
        columns.push(Arc::new(Float64Array::from_iter(
            rows.iter().map(|r| r.outputs.get(k).copied().flatten()),
        )));
    }
    let fields: Vec<Field> = names
        .iter()
        .zip(&columns)
        .map(|(n, c)| {
            Field::new(
                n,
                c.data_type().clone(),
                *c.data_type() == DataType::Float64 || n == "soil_draw",
            )
        })
        .collect();
    let mut meta = std::collections::HashMap::new();
    meta.insert("campaign".to_string(), header.campaign.clone());
    meta.insert("digest".to_string(), header.digest.clone());
    let schema = Arc::new(Schema::new_with_metadata(fields, meta));
    Ok(RecordBatch::try_new(schema, columns)?)
}

/// Writes the summary as Parquet (Snappy) at `path`, through its temporary name.
pub fn write_parquet(path: &Path, header: &Header, rows: &[Row]) -> anyhow::Result<()> {
    let batch = record_batch(header, rows)?;
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
        .set_created_by(format!("testbed-sim {}", env!("CARGO_PKG_VERSION")))
        .build();
    crate::output::write_file(path, |w| {
        let mut writer = parquet::arrow::ArrowWriter::try_new(w, batch.schema(), Some(props))?;
        writer.write(&batch)?;
        writer.close()?;
        Ok(())
    })
}

/// Reads a Parquet summary back as record batches.
pub fn read_parquet(path: &Path) -> anyhow::Result<Vec<RecordBatch>> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)?.build()?;
    Ok(reader.collect::<Result<Vec<_>, _>>()?)
}
