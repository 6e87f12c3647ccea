//! The campaign file (TOML) and its expansion into runs.
//!
//! ```toml
//! name = "driven_slip_load"
//! base = "../scenarios/driven_level.toml"   # relative to this file
//! keep = "summary"                          # or "recordings" (one MCAP per run)
//! seeds = [1, 2]                            # default: the base scenario's seed
//!
//! [set]                                     # fixed changes to the base, dotted keys
//! "sensors.ft_force_noise_n" = 0.002
//!
//! [[axis]]
//! key = "carriage.slip"                     # any key of the scenario, dotted
//! values = [0.2, 0.5, 0.8]
//!
//! [[axis]]
//! key = "leg.load_n"
//! from = 0.4
//! to = 0.8
//! steps = 3                                 # from, to inclusive
//!
//! [soil_class]                              # optional: Monte Carlo over a class
//! class = "mars-drift"
//! draws = 10
//! seed = 7
//! ```
//!
//! Every point's scenario is resolved when the campaign is loaded, so a bad value is an error
//! naming the axis and the value before any run starts.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::Deserialize;

use crate::analysis::population::{Member, sample_soils};
use crate::data::{DataError, FileText, SoilDb, VehicleDb};
use crate::sim::observe::Observers;
use crate::sim::scenario::{ResolvedScenario, Scenario};
use crate::terramech::Soil;

/// The most runs one campaign may hold (points × seeds).
pub const MAX_RUNS: usize = 100_000;

/// The campaign file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CampaignFile {
    pub(super) name: String,
    base: PathBuf,
    #[serde(default)]
    pub(super) keep: Keep,
    pub(super) seeds: Option<Vec<u64>>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default, rename = "axis")]
    pub(super) axes: Vec<AxisSection>,
    pub(super) soil_class: Option<SoilClassSection>,
}

/// `[[axis]]`: a scenario key and its values, listed or as a range.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct AxisSection {
    key: String,
    values: Option<Vec<toml::Value>>,
    from: Option<f64>,
    to: Option<f64>,
    steps: Option<usize>,
}

/// `[soil_class]`: `draws` soils of `class`, each parameter uniform in its published range.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SoilClassSection {
    class: String,
    draws: usize,
    #[serde(default)]
    seed: u64,
}

/// What a campaign keeps of each run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Keep {
    /// The summary row only.
    #[default]
    Summary,
    /// The summary row and the run's MCAP recording.
    Recordings,
}

/// One axis: a dotted scenario key and its values (numbers or text).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The dotted key, e.g. `carriage.slip`.
    pub key: String,
    /// The values, in order.
    pub values: Vec<toml::Value>,
}

impl Axis {
    /// Whether every value is a number (a Float64 column; otherwise text).
    pub fn numeric(&self) -> bool {
        self.values.iter().all(|v| v.is_float() || v.is_integer())
    }
}

/// The Monte-Carlo soils of a `[soil_class]`.
#[derive(Debug, Clone)]
pub struct Draws {
    /// The class.
    pub class: String,
    /// The soils drawn, in draw order.
    pub soils: Vec<Soil>,
}

/// A checked campaign.
#[derive(Debug)]
pub struct Campaign {
    /// Its name.
    pub name: String,
    /// What each run keeps.
    pub keep: Keep,
    /// The axes, in file order.
    pub axes: Vec<Axis>,
    /// The soil draws, with a `[soil_class]`.
    pub draws: Option<Draws>,
    /// The seeds of every point.
    pub seeds: Vec<u64>,
    /// Every point's scenario, resolved (point order).
    pub points: Vec<ResolvedScenario>,
    /// Every point's scenario text (what a kept recording attaches).
    pub texts: Vec<String>,
    /// A digest of the campaign and base files: a manifest of another campaign is refused.
    pub digest: String,
}

/// One run of a campaign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunId {
    /// Its index, in the campaign's order.
    pub run: usize,
    /// Its point.
    pub point: usize,
    /// Its seed's index.
    pub seed: usize,
}

impl Campaign {
    /// Reads, checks and expands the campaign file at `path`.
    /// `observers` checks each point for what its runs' observers read.
    pub fn load(
        path: &Path,
        soils: &SoilDb,
        vehicles: &VehicleDb,
        observers: &dyn Observers,
    ) -> anyhow::Result<Campaign> {
        let (spec, text) = read_file(path)?;
        let file = path.display().to_string();
        let axes = spec
            .axes
            .iter()
            .map(axis)
            .collect::<anyhow::Result<Vec<_>>>()
            .with_context(|| file.clone())?;
        check_keys(&spec, &axes).with_context(|| file.clone())?;
        let (base, base_text) = read_base(path, &spec).with_context(|| file.clone())?;
        let draws = spec
            .soil_class
            .as_ref()
            .map(|c| soil_draws(c, soils, &axes))
            .transpose()?;
        if draws.is_some() && spec.keep == Keep::Recordings {
            bail!(
                "{file}: keep = \"recordings\" with a [soil_class]: a drawn soil is in no database, so its recording could not be resolved or re-simulated; keep the summary"
            );
        }
        let seeds = seeds(&spec, &base).with_context(|| file.clone())?;
        let mut campaign = Campaign {
            name: spec.name,
            keep: spec.keep,
            axes,
            draws,
            seeds,
            points: Vec::new(),
            texts: Vec::new(),
            digest: String::new(),
        };
        let runs = campaign.point_count().saturating_mul(campaign.seeds.len());
        if runs > MAX_RUNS {
            bail!("{file}: {runs} runs (points × seeds): allowed at most {MAX_RUNS}; split the campaign");
        }
        let mut prints = Vec::with_capacity(campaign.point_count());
        for p in 0..campaign.point_count() {
            let (resolved, text, observed) = campaign.resolve_point(p, &base, soils, vehicles, observers)?;
            let print = fingerprint(&resolved) + &observed;
            prints.push(fnv(FNV_OFFSET, print.as_bytes()));
            campaign.points.push(resolved);
            campaign.texts.push(text);
        }
        check_axes_matter(&campaign.axes, &prints, |p| campaign.coordinates(p).0)
            .with_context(|| file.clone())?;
        // The files, the tool and its columns, and every point as resolved (so a shard run on
        // other databases is another campaign).
        let mut parts: Vec<&str> = vec![&text, &base_text, env!("CARGO_PKG_VERSION")];
        parts.extend(super::table::OUTPUTS.iter().map(|(n, _)| *n));
        let hashes: Vec<String> = prints.iter().map(|h| format!("{h:016x}")).collect();
        parts.extend(hashes.iter().map(String::as_str));
        campaign.digest = digest(&parts);
        Ok(campaign)
    }

    /// The number of points: the axes' product, times the soil draws.
    fn point_count(&self) -> usize {
        let draws = self.draws.as_ref().map_or(1, |d| d.soils.len());
        self.axes
            .iter()
            .fold(draws, |n, a| n.saturating_mul(a.values.len()))
    }

    /// The number of runs (points × seeds).
    pub fn runs(&self) -> usize {
        self.points.len() * self.seeds.len()
    }

    /// Run `run`'s point and seed.
    pub fn run_id(&self, run: usize) -> RunId {
        RunId {
            run,
            point: run / self.seeds.len(),
            seed: run % self.seeds.len(),
        }
    }

    /// Point `p`'s index along each axis (the first axis slowest) and its soil draw.
    pub fn coordinates(&self, p: usize) -> (Vec<usize>, Option<usize>) {
        let (mut rest, draw) = match &self.draws {
            Some(d) => (p / d.soils.len(), Some(p % d.soils.len())),
            None => (p, None),
        };
        let mut idx = vec![0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            idx[k] = rest % a.values.len();
            rest /= a.values.len();
        }
        (idx, draw)
    }

    /// Point `p`'s scenario: the base with the axes' values set, the drawn soil in place; its
    /// text, and what `observers` will do in its runs.
    fn resolve_point(
        &self,
        p: usize,
        base: &toml::Table,
        soils: &SoilDb,
        vehicles: &VehicleDb,
        observers: &dyn Observers,
    ) -> anyhow::Result<(ResolvedScenario, String, String)> {
        let (idx, draw) = self.coordinates(p);
        let mut table = base.clone();
        let mut label = Vec::new();
        for (a, &i) in self.axes.iter().zip(&idx) {
            set_key(&mut table, &a.key, a.values[i].clone())?;
            label.push(format!("{} = {}", a.key, a.values[i]));
        }
        if let Some(d) = &self.draws {
            // The class's first member names the soil (its body's gravity); the draw replaces
            // its parameters below.
            set_key(
                &mut table,
                "soil.id",
                toml::Value::String(soils.class(&d.class)[0].id.clone()),
            )?;
            label.push(format!("soil draw {}", draw.unwrap_or(0)));
        }
        let what = || format!("campaign {}, point {p} ({})", self.name, label.join(", "));
        let text = toml::to_string(&table).with_context(what)?;
        let scenario = Scenario::parse("<campaign point>", &text).with_context(what)?;
        let mut resolved = scenario.resolve(soils, vehicles).with_context(what)?;
        let observed = observers.check(&resolved).with_context(what)?;
        let steps = (resolved.scenario.duration_s / resolved.scenario.dt_s).round();
        if steps > crate::sim::run::DEFAULT_MAX_STEPS as f64 {
            bail!(
                "{}: {} steps (duration_s / dt_s) exceed the bound of {} a run may take",
                what(),
                crate::query::count(steps),
                crate::sim::run::DEFAULT_MAX_STEPS
            );
        }
        if let (Some(d), Some(k)) = (&self.draws, draw) {
            resolved.contact.soil = d.soils[k].clone();
            resolved.soil_id = format!("{} draw {k}", d.class);
        }
        Ok((resolved, text, observed))
    }
}

/// Refuses an axis two of whose values give the same run at every value of the other axes
/// (`hashes`: each point's run's print, `coordinates`: a point's index along each axis): a
/// key the base scenario ignores (a foot size under a vehicle's foot, a brake force on a
/// driven carriage). An axis that matters for some values of another (a slip with a mode
/// axis) passes.
pub(super) fn check_axes_matter(
    axes: &[Axis],
    hashes: &[u64],
    coordinates: impl Fn(usize) -> Vec<usize>,
) -> anyhow::Result<()> {
    for (k, a) in axes.iter().enumerate() {
        // Per value, the hash of its points' prints in point order: the other axes run
        // through the same order for every value, so equal hashes mean equal runs
        // everywhere.
        let mut along = vec![FNV_OFFSET; a.values.len()];
        for (p, h) in hashes.iter().enumerate() {
            let v = coordinates(p)[k];
            along[v] = fnv(along[v], &h.to_le_bytes());
        }
        for i in 1..along.len() {
            if let Some(j) = (0..i).find(|&j| along[j] == along[i]) {
                bail!(
                    "axis {}: values {} and {} give the same run: the base scenario does not use this key (e.g. a foot size under foot.vehicle, a brake force on a driven carriage)",
                    a.key,
                    a.values[j],
                    a.values[i]
                );
            }
        }
    }
    Ok(())
}

/// The campaign file at `path`, parsed (errors name the line and key) with its name checked,
/// and its text.
pub(super) fn read_file(path: &Path) -> anyhow::Result<(CampaignFile, String)> {
    let (file, text) = FileText::read(path, "campaign")?;
    let spec: CampaignFile = FileText {
        file: &file,
        text: &text,
    }
    .parse()?;
    crate::names::check_file_stem("name", &spec.name)?;
    Ok((spec, text))
}

/// An `[[axis]]` checked: a key, and values listed or a range.
pub(super) fn axis(a: &AxisSection) -> anyhow::Result<Axis> {
    let key = &a.key;
    if key.split('.').any(str::is_empty) {
        bail!("axis key = '{key}': allowed a dotted scenario key such as carriage.slip");
    }
    let values = match (&a.values, a.from, a.to, a.steps) {
        (Some(v), None, None, None) if v.iter().any(|x| x.as_float().is_some_and(|f| !f.is_finite())) => {
            bail!("axis {key}: a value is not finite: allowed finite numbers, text or true/false")
        }
        (Some(v), None, None, None) if !v.is_empty() => v.clone(),
        (Some(_), None, None, None) => bail!("axis {key}: values = []: allowed one value or more"),
        (None, Some(from), Some(to), Some(steps)) => {
            if !(from.is_finite() && to.is_finite()) || steps < 1 {
                bail!(
                    "axis {key}: from = {from}, to = {to}, steps = {steps}: allowed finite ends and steps ≥ 1"
                );
            }
            let v = if steps == 1 {
                vec![from]
            } else {
                crate::analysis::sweep::linspace(from, to, steps)
            };
            v.into_iter().map(toml::Value::Float).collect()
        }
        _ => bail!("axis {key}: give values = [...], or from, to and steps"),
    };
    for v in &values {
        if !(v.is_float() || v.is_integer() || v.is_str() || v.is_bool()) {
            bail!("axis {key}: value {v}: allowed numbers, text or true/false");
        }
    }
    Ok(Axis {
        key: key.clone(),
        values,
    })
}

/// The base scenario as a table, with `[set]` applied, and its text.
pub(super) fn read_base(path: &Path, spec: &CampaignFile) -> anyhow::Result<(toml::Table, String)> {
    let base_path = path.parent().unwrap_or(Path::new("")).join(&spec.base);
    let base_file = base_path.display().to_string();
    let base_text = std::fs::read_to_string(&base_path)
        .with_context(|| format!("base = '{}': cannot read {base_file}", spec.base.display()))?;
    let mut base: toml::Table =
        toml::from_str(&base_text).map_err(|e| DataError::from_toml(&base_file, &base_text, &e))?;
    for (key, value) in leaves(&spec.set, "") {
        set_key(&mut base, &key, value).context("[set]")?;
    }
    Ok((base, base_text))
}

/// The seeds: given (distinct), or the base scenario's (after `[set]`; 1 by default).
fn seeds(spec: &CampaignFile, base: &toml::Table) -> anyhow::Result<Vec<u64>> {
    let seeds = match &spec.seeds {
        Some(s) if s.is_empty() => bail!("seeds = []: allowed one seed or more"),
        Some(s) => s.clone(),
        None => {
            let seed = base.get("seed").map_or(Ok(1), |v| {
                v.as_integer()
                    .and_then(|i| u64::try_from(i).ok())
                    .with_context(|| format!("seed = {v}: allowed an integer ≥ 0"))
            })?;
            vec![seed]
        }
    };
    if let Some(d) = seeds
        .iter()
        .enumerate()
        .find_map(|(k, x)| seeds[..k].contains(x).then_some(x))
    {
        bail!("seeds: {d} is given twice: allowed distinct seeds");
    }
    Ok(seeds)
}

/// Refuses a key given twice (two axes, or an axis and `[set]`) and the keys a campaign sets
/// otherwise: the seed (`seeds`) and, with a `[soil_class]`, the soil.
pub(super) fn check_keys(spec: &CampaignFile, axes: &[Axis]) -> anyhow::Result<()> {
    let set = leaves(&spec.set, "");
    let set = set.iter().map(|(k, _)| k.as_str());
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).chain(set).collect();
    for (k, key) in keys.iter().enumerate() {
        if keys[..k].contains(key) {
            bail!("key {key} is given twice (axes and [set]): allowed once");
        }
        if *key == "seed" {
            bail!("key seed: give the seeds as `seeds = [...]`");
        }
        if spec.soil_class.is_some() && key.starts_with("soil.id") {
            bail!("key {key} with a [soil_class]: the class's draws choose the soil");
        }
    }
    Ok(())
}

/// The values of `table` under their dotted keys: `[set.sensors] pot_noise_mm = 0` is
/// `sensors.pot_noise_mm`, one key among the base's others, not a section replacing its own.
fn leaves(table: &toml::Table, prefix: &str) -> Vec<(String, toml::Value)> {
    let mut out = Vec::new();
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => out.extend(leaves(t, &key)),
            other => out.push((key, other.clone())),
        }
    }
    out
}

/// What a run of `r` depends on: the resolved model and the scenario values the run reads
/// directly, not the keys resolution ignored. Equal prints, equal runs.
fn fingerprint(r: &ResolvedScenario) -> String {
    let s = &r.scenario;
    let bin = (s.soil.bin_length_m, s.soil.bin_width_m, s.soil.bin_depth_m);
    let direct = (
        bin,
        s.carriage.release_s,
        s.carriage.mode,
        s.duration_s,
        s.dt_s,
        s.solver_iterations,
        s.leg.load_n,
    );
    let model = (
        &r.contact,
        r.tilt,
        r.gravity,
        r.spring,
        r.hip,
        r.gait,
        r.settle,
        r.mode,
        r.slip,
        r.clearance,
    );
    format!(
        "{direct:?} {model:?} {:?} {} {:?} {:?}",
        r.sensors, r.soil_id, r.vehicle_id, r.estimator
    )
}

/// The `[soil_class]` draws.
fn soil_draws(c: &SoilClassSection, soils: &SoilDb, axes: &[Axis]) -> anyhow::Result<Draws> {
    if axes.iter().any(|a| a.key == "soil.id") {
        bail!("an axis on soil.id and a [soil_class] both choose the soil: give one");
    }
    let members = crate::query::class_members(soils, "soil_class.class", &c.class)?;
    if c.draws == 0 {
        bail!("soil_class.draws = 0: allowed 1 or more");
    }
    let body = &members[0].body;
    if let Some(m) = members.iter().find(|m| &m.body != body) {
        bail!(
            "soil_class.class = '{}' mixes bodies ({body}, {}): allowed a class on one body",
            c.class,
            m.body
        );
    }
    let members: Vec<Member> = members.into_iter().map(Member::from).collect();
    let drawn = sample_soils(&members, c.draws, c.seed);
    for (k, s) in drawn.iter().enumerate() {
        s.validate()
            .with_context(|| format!("soil_class draw {k} of {}", c.class))?;
    }
    Ok(Draws {
        class: c.class.clone(),
        soils: drawn,
    })
}

/// Sets the dotted `key` of `table` to `value`, making the tables on the way.
pub(super) fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> anyhow::Result<()> {
    let (head, last) = key.rsplit_once('.').map_or((None, key), |(h, l)| (Some(h), l));
    let mut t = table;
    for part in head.into_iter().flat_map(|h| h.split('.')) {
        let entry = t
            .entry(part)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .with_context(|| format!("key = '{key}': '{part}' is a value of the scenario, not a section"))?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// FNV-1a's start.
pub(super) const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// `h` with `bytes` folded in (64-bit FNV-1a).
pub(super) fn fnv(h: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// A 64-bit FNV-1a digest of the texts, each ended by 0xff, in hex: what a manifest is
/// checked against.
fn digest(texts: &[&str]) -> String {
    let h = texts
        .iter()
        .fold(FNV_OFFSET, |h, t| fnv(fnv(h, t.as_bytes()), &[0xff]));
    format!("{h:016x}")
}
