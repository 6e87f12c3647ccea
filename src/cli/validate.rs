//! `testbed-sim validate [SUITE] [--report DIR]`: the simulated testbed against the analytic
//! model. Exit 0 when every curve and run is within the suite's tolerances, 1 when any is not
//! (naming them), 2 for bad input.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

use super::run::TESTBED_URDF;
use super::{DbArgs, Output};
use crate::validation::baseline::{self, Baseline};
use crate::validation::{
    Perturbation, SelfTest, SimMutation, SoilField, Suite, SuiteResult, report, run_suite,
};

/// Arguments of `validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// A suite file, or a directory whose *.toml files are suites; default:
    /// scenarios/validation when it exists here (in the checkout), else the built-in suite
    /// (that directory's default.toml and its baseline, as this binary was built).
    suite: Option<PathBuf>,
    /// Write validation.json, summary.md, a plot per curve and the generated scenarios here.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Scale one parameter of the simulated soil only (not the model's), e.g. cohesion=1.2:
    /// checks that the gate notices a soil unlike its record.
    #[arg(long, value_name = "FIELD=FACTOR")]
    perturb: Option<String>,
    /// Change one law of the simulated soil only (G4's discrimination self-test: the gate
    /// must fail): unscaled_shear_modulus, bekker_exponent, rake_plus_10, linear_shear,
    /// shear_along_motion, wedge_weight_x2, no_flank_friction, face_width_from_length,
    /// moved_soil_lost, no_excavation, excavation_of_whole_depth, yield_at_first_touch,
    /// level_face_motion or face_on_undisturbed_surface.
    #[arg(long, value_name = "NAME", value_parser = parse_mutation)]
    mutate: Option<SimMutation>,
    /// Rewrite each suite's baseline (G2: `baseline/<suite>.json` next to the suite) from
    /// this run, printing what moved. Without it, a run whose curves moved from the baseline
    /// fails.
    #[arg(long)]
    bless: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    overwrite: super::OverwriteArgs,
    #[command(flatten)]
    db: DbArgs,
}

fn parse_mutation(s: &str) -> Result<SimMutation, String> {
    SimMutation::parse(s).ok_or_else(|| {
        let names: Vec<&str> = SimMutation::ALL.iter().map(|(_, n)| *n).collect();
        format!("'{s}': allowed {}", names.join(", "))
    })
}

fn parse_perturbation(s: &str) -> anyhow::Result<Perturbation> {
    let allowed = SoilField::NAMES.join(", ");
    let (field, factor) = s
        .split_once('=')
        .with_context(|| format!("--perturb = '{s}': expected FIELD=FACTOR with FIELD one of {allowed}"))?;
    let field = SoilField::parse(field.trim())
        .with_context(|| format!("--perturb field '{field}': allowed {allowed}"))?;
    let factor: f64 = factor
        .trim()
        .parse()
        .ok()
        .filter(|f: &f64| f.is_finite() && *f > 0.0)
        .with_context(|| format!("--perturb factor '{factor}': allowed a finite number > 0"))?;
    Ok(Perturbation { field, factor })
}

/// The default suite, built in so that an installed binary validates anywhere.
pub(super) const BUILTIN_SUITE: &str = include_str!("../../scenarios/validation/default.toml");
/// Its G2 baseline.
const BUILTIN_BASELINE: &str = include_str!("../../scenarios/validation/baseline/default.json");
/// Where the suites live in a checkout.
const SUITE_DIR: &str = "scenarios/validation";

/// A suite to run: its text, its G2 baseline, and where `--bless` writes that baseline.
struct SuiteSource {
    /// The file's name in messages.
    label: String,
    text: String,
    baseline: Option<Baseline>,
    /// `None` for the built-in suite.
    baseline_path: Option<PathBuf>,
}

impl SuiteSource {
    fn file(path: &Path) -> anyhow::Result<SuiteSource> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let name = Suite::parse(&path.display().to_string(), &text)?.name;
        let baseline_path = Baseline::path(path, &name);
        Ok(SuiteSource {
            label: path.display().to_string(),
            baseline: Baseline::read(&baseline_path)?,
            baseline_path: Some(baseline_path),
            text,
        })
    }

    fn builtin() -> anyhow::Result<SuiteSource> {
        let baseline = serde_json::from_str(BUILTIN_BASELINE).context("the built-in baseline")?;
        Ok(SuiteSource {
            label: format!("{SUITE_DIR}/default.toml (built in)"),
            text: BUILTIN_SUITE.to_string(),
            baseline: Some(baseline),
            baseline_path: None,
        })
    }
}

/// The suites named by the command line: a file, a directory's files, or by default the
/// checkout's suites when run in one and the built-in suite elsewhere.
fn suite_sources(path: Option<&Path>) -> anyhow::Result<Vec<SuiteSource>> {
    let path = match path {
        Some(p) => p,
        None if Path::new(SUITE_DIR).is_dir() => Path::new(SUITE_DIR),
        None => return Ok(vec![SuiteSource::builtin()?]),
    };
    suite_files(path)?.iter().map(|f| SuiteSource::file(f)).collect()
}

fn suite_files(path: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("reading suite directory {}", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        anyhow::bail!("suite directory {} holds no .toml suite", path.display());
    }
    Ok(files)
}

/// G2: compares the suite's curves with its committed baseline, or rewrites it (`--bless`);
/// clears `pass` on a change. Returns the report's text.
fn regression(
    bless: bool,
    source: &SuiteSource,
    result: &SuiteResult,
    pass: &mut bool,
) -> anyhow::Result<String> {
    let path = match &source.baseline_path {
        Some(p) => p.clone(),
        None => PathBuf::from(format!("{SUITE_DIR}/baseline/{}.json (built in)", result.suite)),
    };
    let new = Baseline::of(result);
    let old = &source.baseline;
    let changes = old.as_ref().map(|o| o.changes(&new)).unwrap_or_default();
    let diff = baseline::diff_text(&changes);
    if bless {
        let Some(path) = &source.baseline_path else {
            anyhow::bail!(
                "--bless: the built-in suite has no baseline file to rewrite; run in the checkout, or pass a suite file"
            );
        };
        new.write(path)?;
        let what = if old.is_none() { "written" } else { "rewritten" };
        return Ok(format!(
            "\nG2 baseline {what}: {}; {} change(s):\n{diff}",
            path.display(),
            changes.len()
        ));
    }
    match old {
        None => Ok(format!(
            "\nG2: no baseline at {} (run with --bless to write one)\n",
            path.display()
        )),
        Some(_) if changes.is_empty() => Ok(format!(
            "\nG2: the curves match the baseline {} (within {} relative)\n",
            path.display(),
            baseline::TOLERANCE
        )),
        Some(_) => {
            *pass = false;
            eprintln!(
                "validate: suite '{}' moved from its baseline {}:\n{diff}",
                result.suite,
                path.display()
            );
            Ok(format!(
                "\nG2: **{} change(s)** from the baseline {} (bless with --bless if intended):\n{diff}",
                changes.len(),
                path.display()
            ))
        }
    }
}

/// Runs `validate`.
pub fn run(a: &ValidateArgs) -> anyhow::Result<Output> {
    let (soils, vehicles) = (a.db.soils()?, a.db.vehicles()?);
    if a.bless && (a.perturb.is_some() || a.mutate.is_some()) {
        return Err(crate::terramech::error::ParamError::new(
            "--bless",
            1.0,
            "a run without --perturb and --mutate (a self-test must not become the baseline)",
        )
        .into());
    }
    let change = SelfTest {
        perturbation: a.perturb.as_deref().map(parse_perturbation).transpose()?,
        mutation: a.mutate,
    };
    if let Some(dir) = &a.report {
        crate::output::refuse_nonempty_dir(dir, a.overwrite.force)?;
    }
    let sources = suite_sources(a.suite.as_deref())?;
    if a.bless && sources.iter().any(|s| s.baseline_path.is_none()) {
        anyhow::bail!(
            "--bless: the built-in suite has no baseline file to rewrite; run in the checkout, or pass a suite file"
        );
    }

    // Parse and check every suite before running any.
    let suites: Vec<Suite> = sources
        .iter()
        .map(|f| {
            let s = Suite::parse(&f.label, &f.text)?;
            s.validate().with_context(|| format!("in {}", f.label))?;
            Ok(s)
        })
        .collect::<anyhow::Result<_>>()?;
    let mut text = String::new();
    let mut pass = true;
    for (s, source) in suites.iter().zip(&sources) {
        let dynamics = s.free.len() + s.braked.len() + s.equilibrium.len() + s.trench.len();
        let runs = s.soils.len() * s.feet.len() * (s.slips.len() + 1) + dynamics;
        let bar = super::progress_bar(runs as u64, a.quiet);
        bar.set_message(format!("suite {}", s.name));
        let result = run_suite(s, &soils, &vehicles, TESTBED_URDF, change, &|| bar.inc(1))?;
        bar.finish_and_clear();
        text.push_str(&report::markdown(&result));
        if let Some(dir) = &a.report {
            let dir = if suites.len() > 1 {
                dir.join(&s.name)
            } else {
                dir.clone()
            };
            let files = report::write(&result, &dir)?;
            text.push_str(&format!("\nReport: {} files in {}\n", files.len(), dir.display()));
        }
        text.push_str(&regression(a.bless, source, &result, &mut pass)?);
        text.push('\n');
        pass &= result.pass;
        if !result.pass {
            eprintln!(
                "validate: suite '{}' FAILED: {}",
                s.name,
                result.failures().join(", ")
            );
        }
    }
    Ok(Output {
        text,
        code: if pass { 0 } else { 1 },
    })
}
