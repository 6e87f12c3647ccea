//! The argument group `rover dbp` and `rover climb` share: the rover, its soil, its gait and
//! how long it walks; resolved into the rover's settings on that soil.

use std::path::Path;

use super::{DbArgs, GravityArg};
use crate::data::VehicleRecord;
use crate::sim::rover::gait::RoverGait;
use crate::sim::rover::{Floor, RoverConfig};
use crate::sim::soil_contact::ContactModel;

/// `--gait` of the rover commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RoverGaitArg {
    /// One leg in swing at a time (duty (n − 1)/n).
    Wave,
    /// Six legs, two in swing, one a side (duty 2/3).
    Ripple,
    /// Alternate legs together (duty 1/2).
    Tripod,
    /// Four legs: the wave's order at duty 5/6, statically stable.
    Crawl,
}

/// The rover on its soil. Non-SI units (mm) exist only here.
#[derive(Debug, Clone, clap::Args)]
pub struct WalkArgs {
    /// Vehicle id (see `testbed-sim vehicles`); it needs a `[vehicle.rover]` section.
    #[arg(long)]
    pub(super) vehicle: String,
    /// Soil id (see `testbed-sim soils`).
    #[arg(long)]
    pub(super) soil: String,
    #[command(flatten)]
    pub(super) gravity: GravityArg,
    /// The gait.
    #[arg(long, value_enum, default_value_t = RoverGaitArg::Wave)]
    pub(super) gait: RoverGaitArg,
    /// Gait cycles walked at each level (or tilt) before measuring.
    #[arg(long, default_value_t = 1)]
    pub(super) settle_cycles: u32,
    /// Gait cycles measured at each level (or tilt).
    #[arg(long, default_value_t = 2)]
    pub(super) measure_cycles: u32,
    /// Commanded body speed [mm/s]. Default: a tenth of the body's length per second.
    #[arg(long, value_name = "MM_S")]
    pub(super) speed_mm_s: Option<f64>,
    #[command(flatten)]
    pub(super) db: DbArgs,
}

/// [`WalkArgs`] resolved.
pub(super) struct Walk {
    /// The vehicle.
    pub(super) record: VehicleRecord,
    /// The soil's id.
    pub(super) soil_id: String,
    /// Gravity [m/s²].
    pub(super) gravity: f64,
    /// The rover's settings on the soil, level.
    pub(super) config: RoverConfig,
}

impl WalkArgs {
    /// The vehicle, the soil and the rover's settings, checked: exit 2 naming the argument.
    pub(super) fn setup(&self) -> anyhow::Result<Walk> {
        let (soils, vehicles) = (self.db.soils()?, self.db.vehicles()?);
        let record = vehicles.get(&self.vehicle)?;
        let Some(rover) = &record.rover else {
            anyhow::bail!(
                "vehicle '{}' has no [vehicle.rover] (body, hips, links, limits): the rover commands need it",
                record.id
            );
        };
        let srec = soils.get(&self.soil)?;
        let (g, _) = crate::query::resolve_gravity(self.gravity.gravity.as_deref(), &[srec])?;
        let contact = ContactModel::with_defaults(
            srec.soil.clone(),
            record.vehicle.leg,
            g,
            record.vehicle.stepping_angle,
        );
        let gait = match self.gait {
            RoverGaitArg::Wave => RoverGait::Wave,
            RoverGaitArg::Ripple => RoverGait::Ripple,
            RoverGaitArg::Tripod => RoverGait::Tripod,
            RoverGaitArg::Crawl => RoverGait::Crawl,
        };
        let mut config = RoverConfig::for_rover(rover, gait, Floor::Soil(contact), g);
        if let Some(v) = self.speed_mm_s {
            if !(v.is_finite() && v > 0.0 && v <= 1e4) {
                anyhow::bail!("--speed-mm-s = {v}: allowed a speed in (0, 10000]");
            }
            config.speed = v * 1e-3;
        }
        if self.measure_cycles == 0 {
            anyhow::bail!("--measure-cycles = 0: allowed 1 or more");
        }
        Ok(Walk {
            record: record.clone(),
            soil_id: srec.id.clone(),
            gravity: g,
            config,
        })
    }
}

/// `--csv FILE` checked before any walking: not over an existing file without `force`, in a
/// folder that exists.
pub(super) fn check_csv(out: Option<&Path>, force: bool) -> anyhow::Result<()> {
    if let Some(out) = out {
        crate::output::refuse_existing([out], force)?;
        let parent = out.parent().filter(|p| !p.as_os_str().is_empty());
        if parent.is_some_and(|p| !p.is_dir()) {
            anyhow::bail!("--csv {}: its folder does not exist", out.display());
        }
    }
    Ok(())
}
