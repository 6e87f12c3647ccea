//! The `testbed-sim` command line: clap arguments → validated inputs → `run` → exit code.
//!
//! Exit codes: 0 success, 1 a validation outside tolerance, 2 bad input (usage, unknown id, value out of range, broken data file)
//! or a failed run, 3 a NO-GO verdict from `assess`, 130 a run interrupted by Ctrl-C (its
//! recording is finished and readable).

mod assess;
mod campaign;
mod dbp_tables;
mod figures;
mod grid;
mod identify;
mod list;
mod predict;
mod rover;
mod rover_args;
mod rover_climb;
mod rover_run;
mod run;
mod sweep;
mod validate;
mod view;

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::data::{SoilDb, VehicleDb};

/// Legged planetary rover traction: LPTPT analytic model and single-leg testbed.
#[derive(Debug, Parser)]
#[command(name = "testbed-sim", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a simulated single-leg testbed scenario and record it to MCAP.
    Run(run::RunArgs),
    /// Turn a recording into a rich Rerun recording (.rrd), optionally opened in a viewer.
    View(view::ViewArgs),
    /// Write a finished copy of a recording, also of one a killed run left truncated.
    Recover(view::RecoverArgs),
    /// Force breakdown for one vehicle on one soil (LPTPT, paper eqs. 1-10).
    Predict(predict::PredictArgs),
    /// List the soil database.
    Soils(list::ListSoilsArgs),
    /// List the vehicle database.
    Vehicles(list::ListVehiclesArgs),
    /// Sweep sinkage, slip, mass, stepping angle or soil; write CSV, JSON and a plot.
    Sweep(sweep::SweepArgs),
    /// Drawbar pull of many designs (soils × vehicles) over slip × sinkage, fast; one CSV.
    Grid(grid::GridArgs),
    /// Regenerate the paper's figures 3, 5, 6, 7, 9 and Table 1 from the model.
    Figures(figures::FiguresArgs),
    /// GO / NO-GO for a slope: available thrust against m g sin(slope) × margin.
    Assess(assess::AssessArgs),
    /// Validate the simulated testbed against the analytic model (exit 1 on a regression).
    Validate(validate::ValidateArgs),
    /// Identify soil parameters from plate-sinkage and shear tests, with uncertainty and verdicts.
    Identify(identify::IdentifyArgs),
    /// Many testbed runs over axes, soil draws and seeds, in parallel or sharded; CSV + Parquet.
    Campaign(campaign::CampaignArgs),
    /// The walking rover of a vehicle: its URDF, its drawbar pull on a soil.
    #[command(subcommand)]
    Rover(rover::RoverCommand),
}

/// What a command prints and the exit code it ends with.
pub(crate) struct Output {
    text: String,
    code: u8,
}

impl From<String> for Output {
    fn from(text: String) -> Self {
        Output { text, code: 0 }
    }
}

/// Output format of tabular commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text for a terminal.
    Table,
    /// One self-describing JSON document.
    Json,
    /// A header line and data lines.
    Csv,
}

/// `--max-points`: the bound on a sweep's, grid's or Monte-Carlo assessment's points, checked
/// before anything is allocated (a clear error, not an out-of-memory kill).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct PointBound {
    /// Refuse more points than this (sweep values × soils × gaits; grid slips × sinkages ×
    /// soils × vehicles; Monte-Carlo samples). A sweep keeps about 2 kB per point.
    #[arg(long, value_name = "N", default_value_t = 2_000_000)]
    pub(crate) max_points: u64,
}

impl PointBound {
    /// An error naming `what` if `n` points exceed the bound.
    pub(crate) fn check(&self, what: &str, n: f64) -> anyhow::Result<()> {
        if n <= self.max_points as f64 {
            return Ok(());
        }
        Err(over_bound(what, n, "points", self.max_points, "--max-points"))
    }
}

pub(crate) use crate::query::over_bound;

/// `--force`: the one overwrite policy of every command (see [`crate::output`]).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct OverwriteArgs {
    /// Overwrite outputs that exist already (without it they are refused).
    #[arg(long)]
    pub(crate) force: bool,
}

/// `--soils` / `--vehicles`: a user database replacing the built-in one.

#[derive(Debug, Clone, clap::Args)]
pub struct DbArgs {
    /// Soil database to use instead of the built-in assets/soils.toml.
    #[arg(long, value_name = "FILE")]
    soils: Option<PathBuf>,
    /// Vehicle database to use instead of the built-in assets/vehicles.toml.
    #[arg(long, value_name = "FILE")]
    vehicles: Option<PathBuf>,
}

impl DbArgs {
    pub(crate) fn soils(&self) -> anyhow::Result<SoilDb> {
        Ok(match &self.soils {
            Some(p) => SoilDb::load(p)?,
            None => SoilDb::builtin(),
        })
    }
    pub(crate) fn vehicles(&self) -> anyhow::Result<VehicleDb> {
        Ok(match &self.vehicles {
            Some(p) => VehicleDb::load(p)?,
            None => VehicleDb::builtin(),
        })
    }
}

/// `--draught` and `--no-active-tension`: the model's choices, spelled the same in every command.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// N-factors of the draught force.
    #[arg(long, value_enum, default_value_t = DraughtArg::Mckyes2d)]
    draught: DraughtArg,
    /// Drop the tension zone of the Rankine active pressure (Fa >= 0 then).
    #[arg(long)]
    no_active_tension: bool,
}

/// `--model`: which model answers, spelled the same in `predict`, `sweep` and `grid`.
#[derive(Debug, Clone, clap::Args)]
pub struct WhichModel {
    /// Which model answers: `lptpt` (the paper's) or `rft` (resistive force theory, for dry
    /// cohesionless media only, with LPTPT at the same sinkage beside it; a soil whose cohesion
    /// makes over 5 % of Reece's force is refused, with that share).
    #[arg(long, value_enum, default_value_t = PredictModel::Lptpt)]
    pub(crate) model: PredictModel,
}

/// `--model` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PredictModel {
    /// The paper's LPTPT (default).
    Lptpt,
    /// Resistive force theory (Li, Zhang & Goldman 2013), planar, generic coefficients.
    Rft,
}

/// `--draught` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DraughtArg {
    /// McKyes 2-D planar wedge (default).
    #[value(name = "mckyes-2d")]
    Mckyes2d,
    /// McKyes–Ali 3-D wedge with side crescents (narrow legs).
    #[value(name = "mckyes-ali-3d")]
    MckyesAli3d,
}

impl ModelArgs {
    /// The model's options.
    pub(crate) fn options(&self) -> crate::terramech::ModelOptions {
        use crate::terramech::DraughtModel;
        crate::terramech::ModelOptions {
            draught: match self.draught {
                DraughtArg::Mckyes2d => DraughtModel::Planar2d,
                DraughtArg::MckyesAli3d => DraughtModel::SideCrescent3d,
            },
            active_tension: !self.no_active_tension,
        }
    }
}

/// `--vehicle` and `--gait`: one vehicle of the database and the gaits it is evaluated in.
#[derive(Debug, Clone, clap::Args)]
pub struct VehicleArgs {
    /// Vehicle id (see `testbed-sim vehicles`).
    #[arg(long)]
    pub(crate) vehicle: String,
    /// Gaits, comma-separated: wave (legs − 1 in stance), ripple (⌊2 legs / 3⌋), tripod (half
    /// the legs), each one the vehicle lists. Default: every gait of the vehicle (`predict`
    /// takes one, default the vehicle's first).
    #[arg(long, value_delimiter = ',')]
    pub(crate) gait: Vec<String>,
}

impl VehicleArgs {
    /// The vehicle's record and the gaits asked for (checked against the vehicle's), or all of
    /// its gaits.
    pub(crate) fn select<'a>(
        &self,
        db: &'a VehicleDb,
    ) -> anyhow::Result<(&'a crate::data::VehicleRecord, Vec<crate::terramech::Gait>)> {
        let vrec = db.get(&self.vehicle)?;
        let gaits = crate::query::parse_gaits(&self.gait, &vrec.id, &vrec.vehicle.gaits)?;
        Ok((vrec, gaits))
    }
}

/// `--gravity`: a body's preset or a value; by default the soils' body.
#[derive(Debug, Clone, clap::Args)]
pub struct GravityArg {
    /// Gravity: earth, mars, moon, or a value in m/s². Default: the soils' body.
    #[arg(long)]
    pub(crate) gravity: Option<String>,
}

/// `--soil` / `--soil-class`: several soils by id, or every member of a class.
#[derive(Debug, Clone, clap::Args)]
pub struct SoilSelection {
    /// Soil ids (comma-separated or repeated); see `testbed-sim soils`.
    #[arg(long, value_delimiter = ',')]
    pub(crate) soil: Vec<String>,
    /// All the soils of a class instead (see `testbed-sim soils`).
    #[arg(long)]
    pub(crate) soil_class: Option<String>,
}

impl SoilSelection {
    /// The selected records of `db`.
    pub(crate) fn select<'a>(&self, db: &'a SoilDb) -> anyhow::Result<Vec<&'a crate::data::SoilRecord>> {
        crate::query::select_soils(db, &self.soil, self.soil_class.as_deref())
    }
}

/// Entry point used by `main`: parses the arguments, runs, maps errors to exit code 2.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<Output> = match cli.command {
        Command::Run(a) => run::run(&a).map(Output::from),
        Command::View(a) => view::run(&a).map(Output::from),
        Command::Recover(a) => view::recover(&a).map(Output::from),
        Command::Predict(a) => predict::run(&a).map(Output::from),
        Command::Soils(a) => list::run_soils(&a).map(Output::from),
        Command::Vehicles(a) => list::run_vehicles(&a).map(Output::from),
        Command::Sweep(a) => sweep::run(&a).map(Output::from),
        Command::Grid(a) => grid::run(&a).map(Output::from),
        Command::Figures(a) => figures::run(&a).map(Output::from),
        Command::Assess(a) => assess::run(&a),
        Command::Validate(a) => validate::run(&a),
        Command::Identify(a) => identify::run(&a).map(Output::from),
        Command::Campaign(a) => campaign::run(&a).map(Output::from),
        Command::Rover(c) => rover::run(&c).map(Output::from),
    };
    match result.and_then(|out| emit(&out.text).map(|_| out.code)) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            // 130 is the shell's code for a run stopped by SIGINT.
            if e.downcast_ref::<crate::sim::run::Interrupted>().is_some() {
                ExitCode::from(130)
            } else {
                ExitCode::from(2)
            }
        }
    }
}

/// Writes `text` to stdout; a closed pipe (`| head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// `--gravity`, or the gravity of the soils' common body.
pub(crate) fn resolve_gravity(
    arg: &GravityArg,
    soils: &[&crate::data::SoilRecord],
) -> anyhow::Result<(f64, String)> {
    crate::query::resolve_gravity(arg.gravity.as_deref(), soils)
}

/// A progress bar on a terminal (stderr), hidden otherwise or when `quiet`.
pub(crate) fn progress_bar(len: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} {msg} [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}
