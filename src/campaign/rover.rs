//! Campaigns over rover scenarios (`scenarios/rover_*.toml`): the axes of a campaign file (the
//! gait, the soil, the slope, the speed: any key of the rover scenario, dotted) over a rover
//! base, each point's drawbar protocol walked on its own soil, and LPTPT's gait-summed pull at
//! the slip and sinkage the rover reached beside every level. The tether's levels are a point's
//! rows (one walk raises them), so gait × soil × slope × level is one command.
//!
//! What a testbed campaign has and this has not yet: seeds (a rover run has no noise), soil
//! draws, kept recordings, shards and resuming from a manifest; a file that asks for one is
//! refused naming the key.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, bail};
use rayon::prelude::*;

use super::spec::{self, Axis};
use crate::data::{SoilDb, VehicleDb};
use crate::plot::{Chart, Series, Style};
use crate::report::csv_text;
use crate::sim::rover::RoverModel;
use crate::sim::rover::drawbar::{self, DrawbarPoint, Lptpt};
use crate::sim::rover::scenario::{ResolvedRover, RoverScenario};

/// Whether the campaign file at `path` runs over a rover scenario (its base has `[rover]`).
pub fn is_rover_campaign(path: &Path) -> anyhow::Result<bool> {
    let (file, _) = spec::read_file(path)?;
    let (base, _) = spec::read_base(path, &file)?;
    Ok(base.contains_key("rover"))
}

/// A checked rover campaign.
#[derive(Debug)]
pub struct RoverCampaign {
    /// Its name.
    pub name: String,
    /// The axes, in file order.
    pub axes: Vec<Axis>,
    /// Every point's scenario, resolved (the first axis slowest).
    pub points: Vec<ResolvedRover>,
}

/// What one point's walk gave.
#[derive(Debug)]
pub struct PointOutcome {
    /// The levels walked, up to and including the first with a negative speed or with the
    /// body on the floor.
    pub levels: Vec<DrawbarPoint>,
    /// LPTPT's gait-summed pull at each level's slip and sinkage, the vehicle's stepping angle
    /// (`None` on a rigid floor, and at a slip outside [0, 1], the model's domain: a level
    /// walked backwards, or pushed downhill faster than commanded).
    pub lptpt: Vec<Option<Lptpt>>,
    /// The rover's weight normal to the floor, m g cos θ [N].
    pub weight: f64,
}

impl PointOutcome {
    /// The index of the highest level the rover held, walking forward with its body off the
    /// floor (`None` when it did not at the first).
    pub fn held(&self) -> Option<usize> {
        self.levels
            .iter()
            .take_while(|p| p.speed > 0.0 && p.body_contact_steps == 0)
            .count()
            .checked_sub(1)
    }

    /// Why the walk stopped short of its last level, in words ("no": it walked them all).
    pub fn stopped(&self) -> String {
        let first = self.held().map_or(0, |i| i + 1);
        match self.levels.get(first) {
            Some(l) if l.body_contact_steps > 0 => format!("body down at {:.2}", l.fraction),
            Some(l) => format!("backwards at {:.2}", l.fraction),
            None => "no".into(),
        }
    }
}

impl RoverCampaign {
    /// Reads, checks and expands the campaign file at `path`: every point resolved, so a bad
    /// value is an error naming the point before any run starts.
    pub fn load(path: &Path, soils: &SoilDb, vehicles: &VehicleDb) -> anyhow::Result<RoverCampaign> {
        let (f, _) = spec::read_file(path)?;
        let file = path.display().to_string();
        let refuse = |key: &str, why: &str| anyhow::anyhow!("{file}: {key}: {why}");
        if f.keep != spec::Keep::Summary {
            return Err(refuse(
                "keep = \"recordings\"",
                "a rover campaign keeps its summary only (not yet its recordings): use `rover run` on a point",
            ));
        }
        if f.seeds.is_some() {
            return Err(refuse(
                "seeds",
                "a rover's run has no noise to seed: remove seeds",
            ));
        }
        if f.soil_class.is_some() {
            return Err(refuse(
                "[soil_class]",
                "soil draws are not yet run on rovers: give an axis on soil.id",
            ));
        }
        let axes = f
            .axes
            .iter()
            .map(spec::axis)
            .collect::<anyhow::Result<Vec<_>>>()
            .with_context(|| file.clone())?;
        spec::check_keys(&f, &axes).with_context(|| file.clone())?;
        let (base, _) = spec::read_base(path, &f).with_context(|| file.clone())?;
        let count = axes.iter().fold(1usize, |n, a| n.saturating_mul(a.values.len()));
        if count > spec::MAX_RUNS {
            bail!(
                "{file}: {count} points: allowed at most {}; split the campaign",
                spec::MAX_RUNS
            );
        }
        let mut points = Vec::with_capacity(count);
        let mut prints = Vec::with_capacity(count);
        for p in 0..count {
            let resolved = resolve_point(&f.name, &axes, p, &base, soils, vehicles)?;
            let print = format!(
                "{:?} {:?} {:?}",
                resolved.config, resolved.protocol, resolved.vehicle
            );
            prints.push(spec::fnv(spec::FNV_OFFSET, print.as_bytes()));
            points.push(resolved);
        }
        spec::check_axes_matter(&axes, &prints, |p| coordinates(&axes, p)).with_context(|| file.clone())?;
        Ok(RoverCampaign {
            name: f.name,
            axes,
            points,
        })
    }

    /// Walks every point (in parallel, on the current rayon pool), `progress` after each.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> anyhow::Result<Vec<PointOutcome>> {
        self.points
            .par_iter()
            .enumerate()
            .map(|(p, r)| {
                let what = || format!("campaign {}, point {p} ({})", self.name, self.label(p));
                let model = Arc::new(RoverModel::new(&r.vehicle, r.config.clone()).with_context(what)?);
                let levels = drawbar::measure(&model, &r.protocol).with_context(what)?;
                let angle = r.vehicle.vehicle.stepping_angle;
                let lptpt = levels
                    .iter()
                    .map(|l| match (0.0..=1.0).contains(&l.slip) {
                        true => drawbar::lptpt(&model, &r.vehicle, l.slip, l.sinkage, angle),
                        false => Ok(None),
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
                    .with_context(what)?;
                progress();
                let c = model.config();
                let weight = model.mass * c.gravity * c.tilt.cos();
                Ok(PointOutcome {
                    levels,
                    lptpt,
                    weight,
                })
            })
            .collect()
    }

    /// One line per point: the highest level held, its slip, what the feet carried there over
    /// the weight (the tether and, on a slope, m g sin θ: P/W + tan θ), LPTPT's pull over the
    /// weight at that slip (its gross pull: the stance legs' soil force), and why the walk
    /// stopped.
    pub fn table(&self, outcomes: &[PointOutcome]) -> String {
        let width = (0..self.points.len())
            .map(|p| self.label(p).len())
            .max()
            .unwrap_or(4)
            .max(4);
        let mut s = format!(
            "{:>5}  {:<width$}  {:>8}  {:>6}  {:>14}  {:>10}  {:>18}\n",
            "point", "axes", "held P/W", "slip", "P/W + tan θ", "LPTPT DP/W", "stopped"
        );
        for (p, o) in outcomes.iter().enumerate() {
            let tan = self.points[p].config.tilt.tan();
            let held = o.held().map(|i| (&o.levels[i], o.lptpt[i].as_ref()));
            let (pw, slip, carried, model) = match held {
                Some((l, m)) => (
                    format!("{:.2}", l.fraction),
                    format!("{:.3}", l.slip),
                    format!("{:.3}", l.fraction + tan),
                    m.map_or("-".to_string(), |m| format!("{:.3}", m.drawbar_pull / o.weight)),
                ),
                None => ("-".into(), "-".into(), "-".into(), "-".into()),
            };
            let _ = writeln!(
                s,
                "{p:>5}  {:<width$}  {pw:>8}  {slip:>6}  {carried:>14}  {model:>10}  {:>18}",
                self.label(p),
                o.stopped()
            );
        }
        s
    }

    /// Drawbar pull over the weight against slip: each point's levels held (markers; a level
    /// walked backwards has a slip over 1, outside LPTPT's domain, and stays in the CSV only) and LPTPT's gait-summed pull at the same slips and sinkages (a
    /// line), one colour per point.
    pub fn chart(&self, outcomes: &[PointOutcome]) -> Chart {
        let mut series = Vec::new();
        for (p, o) in outcomes.iter().enumerate() {
            let label = self.label(p);
            let held = o.held().map_or(0, |i| i + 1);
            let tan = self.points[p].config.tilt.tan();
            series.push(Series {
                label: format!("{p}: {label}, simulated ((tether + m g sin θ) / W)"),
                points: o.levels[..held]
                    .iter()
                    .map(|l| (l.slip, l.fraction + tan))
                    .collect(),
                style: Style::MarkersIn(p),
            });
            let model: Vec<(f64, f64)> = o.levels[..held]
                .iter()
                .zip(&o.lptpt)
                .filter_map(|(l, m)| m.as_ref().map(|m| (l.slip, m.drawbar_pull / o.weight)))
                .collect();
            if !model.is_empty() {
                series.push(Series {
                    label: format!("{p}: LPTPT (gait-summed) / W"),
                    points: model,
                    style: Style::LineIn(p),
                });
            }
        }
        Chart {
            title: format!("campaign {}: drawbar pull against slip", self.name),
            x_label: "slip 1 − v / v*".into(),
            y_label: "pull / m g cos θ (simulated: net, tether + slope; LPTPT: gross)".into(),
            series,
            ..Chart::default()
        }
    }

    /// Point `p`'s axis values, `key = value, ...`.
    pub fn label(&self, p: usize) -> String {
        label(&self.axes, p)
    }

    /// One CSV row per point and level walked: the axes' values, then the level's
    /// measurement and LPTPT beside it.
    pub fn csv(&self, outcomes: &[PointOutcome]) -> String {
        let mut s = String::from("point,");
        for a in &self.axes {
            s.push_str(&csv_text(&a.key));
            s.push(',');
        }
        s.push_str(
            "vehicle,soil,gait,tilt_deg,commanded_speed_m_s,pull_n,pull_over_weight,speed_m_s,slip,sinkage_m,loaded_feet,\
             soil_thrust_n,swing_drag_n,body_contact_steps,stance_rake_rad,pull_plus_slope_over_weight,lptpt_legs_in_stance,lptpt_dp_n,lptpt_dp_over_weight\n",
        );
        for (p, (r, o)) in self.points.iter().zip(outcomes).enumerate() {
            let values: String = coordinates(&self.axes, p)
                .iter()
                .zip(&self.axes)
                .map(|(&i, a)| csv_text(&value_text(&a.values[i])) + ",")
                .collect();
            let c = &r.config;
            let soil = r.soil_id.as_deref().unwrap_or("rigid floor");
            for (l, m) in o.levels.iter().zip(&o.lptpt) {
                let model = m.as_ref().map_or(",,".to_string(), |m| {
                    let over = m.drawbar_pull / o.weight;
                    format!("{},{},{over}", m.legs_in_stance, m.drawbar_pull)
                });
                let rake = if l.stance_rake.is_finite() {
                    l.stance_rake.to_string()
                } else {
                    String::new()
                };
                let _ = writeln!(
                    s,
                    "{p},{values}{},{},{:?},{},{},{},{},{},{},{},{},{},{},{},{rake},{},{model}",
                    r.vehicle.id,
                    csv_text(soil),
                    c.gait,
                    c.tilt.to_degrees(),
                    c.speed,
                    l.pull,
                    l.fraction,
                    l.speed,
                    l.slip,
                    l.sinkage,
                    l.loaded_feet,
                    l.soil_thrust,
                    l.swing_drag,
                    l.body_contact_steps,
                    l.fraction + c.tilt.tan(),
                );
            }
        }
        s
    }
}

/// Point `p`'s scenario: the base with the axes' values set, resolved.
fn resolve_point(
    name: &str,
    axes: &[Axis],
    p: usize,
    base: &toml::Table,
    soils: &SoilDb,
    vehicles: &VehicleDb,
) -> anyhow::Result<ResolvedRover> {
    let mut table = base.clone();
    for (a, &i) in axes.iter().zip(&coordinates(axes, p)) {
        spec::set_key(&mut table, &a.key, a.values[i].clone())?;
    }
    let what = || format!("campaign {name}, point {p} ({})", label(axes, p));
    let text = toml::to_string(&table).with_context(what)?;
    RoverScenario::parse("<campaign point>", &text)
        .with_context(what)?
        .resolve(soils, vehicles)
        .with_context(what)
}

/// Point `p`'s index along each axis, the first axis slowest.
fn coordinates(axes: &[Axis], p: usize) -> Vec<usize> {
    let mut rest = p;
    let mut idx = vec![0; axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        idx[k] = rest % a.values.len();
        rest /= a.values.len();
    }
    idx
}

/// `key = value, ...` of point `p`.
fn label(axes: &[Axis], p: usize) -> String {
    let idx = coordinates(axes, p);
    let parts: Vec<String> = axes
        .iter()
        .zip(&idx)
        .map(|(a, &i)| format!("{} = {}", a.key, a.values[i]))
        .collect();
    parts.join(", ")
}

/// A value as a cell: text without its quotes.
fn value_text(v: &toml::Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_string)
}
