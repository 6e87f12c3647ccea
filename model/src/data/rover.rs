//! `[vehicle.rover]`: what a walking body needs beyond LPTPT's constants (issue 27): the body
//! box, the hips, three links per leg (coxa, femur, tibia) with their joint and torque limits.
//! The body's mass is what the vehicle's `mass_kg` leaves after the legs, so the two agree.
//!
//! Leg frame (each leg's own, at its hip): X outward from the body's side at coxa 0, Z up.
//! Coxa yaws about +Z on both sides (a positive angle swings a left leg back, a right one
//! forward); femur and tibia pitch about the leg's Y, positive lifting the link's far
//! end (femur) or folding the tibia down under it. Every link lies along its frame's X at 0.

use serde::Deserialize;
use toml::Spanned;

use super::FileText;
use super::error::DataError;

/// The `[vehicle.analogue]` keys a rover must carry unless it has its own `source`.
pub const ROVER_ANALOGUE_FIELDS: [&str; 4] = ["rover.body", "rover.hips", "rover.links", "rover.limits"];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRover {
    body: RawBody,
    hips_x_m: Spanned<Vec<f64>>,
    hip_y_m: Spanned<f64>,
    coxa: RawLink,
    femur: RawLink,
    tibia: RawLink,
    foot_mass_kg: Spanned<f64>,
    joint_limits_deg: RawJoints<[f64; 2]>,
    torque_limits_n_m: RawJoints<f64>,
    #[serde(default)]
    source: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    length_m: Spanned<f64>,
    width_m: Spanned<f64>,
    height_m: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    length_m: Spanned<f64>,
    mass_kg: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJoints<T> {
    coxa: Spanned<T>,
    femur: Spanned<T>,
    tibia: Spanned<T>,
}

/// One leg link: a slender rod along its frame's X.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoverLink {
    /// Length [m].
    pub length: f64,
    /// Mass [kg].
    pub mass: f64,
}

/// A leg joint's range [rad] and torque limit [N·m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoverJoint {
    /// Lower limit [rad].
    pub lower: f64,
    /// Upper limit [rad].
    pub upper: f64,
    /// Torque limit [N·m].
    pub torque: f64,
}

/// The walking body of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Rover {
    /// Body box along travel, across, and height [m].
    pub body_size: [f64; 3],
    /// Body mass [kg]: the vehicle's mass less the legs'.
    pub body_mass: f64,
    /// Hip positions in the body frame (X forward, Y left, at the body's mid-height) [m]: the
    /// left legs front to back, then the right ones.
    pub hips: Vec<[f64; 2]>,
    /// Coxa, femur, tibia.
    pub links: [RoverLink; 3],
    /// The foot's mass [kg] (its shape is the vehicle's foot).
    pub foot_mass: f64,
    /// Coxa, femur, tibia joints.
    pub joints: [RoverJoint; 3],
    /// Where these values come from, when one source gives them.
    pub source: Option<String>,
}

impl Rover {
    /// The leg count.
    pub fn legs(&self) -> usize {
        self.hips.len()
    }

    /// One leg's mass [kg], foot included.
    pub fn leg_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum::<f64>() + self.foot_mass
    }

    /// Whether leg `i` is on the left side.
    pub fn is_left(&self, i: usize) -> bool {
        self.hips[i][1] > 0.0
    }
}

/// The rover of vehicle `id` with `legs` legs of total mass `mass` [kg], checked: every
/// length and mass positive, the hips one pair per leg pair, the limits ordered within ±180°,
/// the torques positive, the body left some mass, and (without a source) each of
/// [`ROVER_ANALOGUE_FIELDS`] named in `analogue`.
pub(super) fn rover(
    src: &FileText,
    id: &str,
    r: RawRover,
    legs: u32,
    mass: f64,
    analogue: &std::collections::BTreeMap<String, String>,
) -> Result<Rover, DataError> {
    let positive = |name: &str, v: &Spanned<f64>| -> Result<f64, DataError> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            return Ok(x);
        }
        let message = format!("vehicle '{id}' field rover.{name} = {x}: allowed a finite number > 0");
        Err(src.err(v.span(), message))
    };
    let body_size = [
        positive("body.length_m", &r.body.length_m)?,
        positive("body.width_m", &r.body.width_m)?,
        positive("body.height_m", &r.body.height_m)?,
    ];
    let hip_y = positive("hip_y_m", &r.hip_y_m)?;
    let hips = hips(src, id, &r.hips_x_m, hip_y, legs)?;
    let mut links = [RoverLink {
        length: 0.0,
        mass: 0.0,
    }; 3];
    for (k, (name, l)) in [("coxa", &r.coxa), ("femur", &r.femur), ("tibia", &r.tibia)]
        .into_iter()
        .enumerate()
    {
        links[k] = RoverLink {
            length: positive(&format!("{name}.length_m"), &l.length_m)?,
            mass: positive(&format!("{name}.mass_kg"), &l.mass_kg)?,
        };
    }
    let foot_mass = positive("foot_mass_kg", &r.foot_mass_kg)?;
    let joints = joints(src, id, &r.joint_limits_deg, &r.torque_limits_n_m)?;
    let body_mass = mass - legs as f64 * (links.iter().map(|l| l.mass).sum::<f64>() + foot_mass);
    if !body_mass.is_finite() || body_mass <= 0.0 {
        let message = format!(
            "vehicle '{id}': the legs' masses (rover.coxa, femur, tibia, foot_mass_kg) times {legs} leave the body {body_mass:.4} kg of mass_kg = {mass}: allowed > 0"
        );
        return Err(src.err(r.foot_mass_kg.span(), message));
    }
    if r.source.is_none()
        && let Some(k) = ROVER_ANALOGUE_FIELDS.iter().find(|k| !analogue.contains_key(**k))
    {
        let message = format!(
            "vehicle '{id}' [vehicle.rover] has no source and [vehicle.analogue] does not name `{k}`: every rover value needs a source or a stated assumption"
        );
        return Err(src.err(r.hip_y_m.span(), message));
    }
    Ok(Rover {
        body_size,
        body_mass,
        hips,
        links,
        foot_mass,
        joints,
        source: r.source,
    })
}

/// The hips: `hips_x_m` front to back, one per leg pair, each at ±`hip_y` [m]; the left side's
/// first.
fn hips(
    src: &FileText,
    id: &str,
    xs_spanned: &Spanned<Vec<f64>>,
    hip_y: f64,
    legs: u32,
) -> Result<Vec<[f64; 2]>, DataError> {
    let xs = xs_spanned.get_ref();
    if xs.windows(2).any(|w| !(w[0] > w[1])) {
        let message = format!(
            "vehicle '{id}' field rover.hips_x_m = {xs:?}: allowed front to back, each hip behind the one before (the legs' names and the wave's order follow it)"
        );
        return Err(src.err(xs_spanned.span(), message));
    }
    if 2 * xs.len() != legs as usize || xs.iter().any(|x| !x.is_finite()) {
        let message = format!(
            "vehicle '{id}' field rover.hips_x_m has {} finite values: allowed one per leg pair ({} for {legs} legs)",
            xs.iter().filter(|x| x.is_finite()).count(),
            legs / 2
        );
        return Err(src.err(xs_spanned.span(), message));
    }
    Ok([hip_y, -hip_y]
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| [x, y]))
        .collect())
}

/// The three joints: limits ordered within [−180°, 180°], torques > 0.
fn joints(
    src: &FileText,
    id: &str,
    limits: &RawJoints<[f64; 2]>,
    torques: &RawJoints<f64>,
) -> Result<[RoverJoint; 3], DataError> {
    let mut out = [RoverJoint {
        lower: 0.0,
        upper: 0.0,
        torque: 0.0,
    }; 3];
    let pairs = [
        ("coxa", &limits.coxa, &torques.coxa),
        ("femur", &limits.femur, &torques.femur),
        ("tibia", &limits.tibia, &torques.tibia),
    ];
    for (k, (name, l, t)) in pairs.into_iter().enumerate() {
        let [lo, hi] = *l.get_ref();
        if !(lo.is_finite() && hi.is_finite() && -180.0 <= lo && lo < hi && hi <= 180.0) {
            let message = format!(
                "vehicle '{id}' field rover.joint_limits_deg.{name} = [{lo}, {hi}]: allowed [lower, upper] with -180 <= lower < upper <= 180"
            );
            return Err(src.err(l.span(), message));
        }
        let torque = *t.get_ref();
        if !(torque.is_finite() && torque > 0.0) {
            let message = format!(
                "vehicle '{id}' field rover.torque_limits_n_m.{name} = {torque}: allowed a finite number > 0"
            );
            return Err(src.err(t.span(), message));
        }
        out[k] = RoverJoint {
            lower: lo.to_radians(),
            upper: hi.to_radians(),
            torque,
        };
    }
    Ok(out)
}
