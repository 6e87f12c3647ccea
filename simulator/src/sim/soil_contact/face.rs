//! The soil ahead of the leading face: LPTPT's draught Fd (Reece with McKyes' factors), active
//! force Fa (Rankine, on the shank) and side friction Ff, evaluated at the rake angle and the
//! face depth of this step, and mobilised elasto-plastically by the face's own displacement.
//!
//! ```text
//! P_max = Fd(α, z_f) + Fa(z_f) + Ff(z_f, N)     LPTPT at this step's rake α and face depth z_f
//! k_f   = P_max / j_m                           mobilised over the length j_m
//! P*    = P − k_f Δx,   |P| ≤ P_max             elasto-plastic, like a node's bristle

//! F_z   = −P_d cot(α + δ)                       the wedge's vertical reaction (McKyes' V, taken
//!                                               positive up), P_d the mobilised draught; a
//!                                               friction: applied while it opposes the foot's
//!                                               vertical motion

//! ```
//! α is the angle between the face and the soil surface on the side it pushes: 90° for a
//! vertical leg, above 90° while the leg leans over the soil it pushes (early in a stroke).
//! **Extension past 90°**: the planar wedge as it is, as long as its widest failure angle
//! 180° − α − δ − φ is at least [`MIN_WEDGE_DEG`]; steeper overhangs are held at that limit
//! (a sliver wedge is where Coulomb factors overpredict most, see `reece`). The table is built
//! from 20° (the model's smallest stepping angle) in 1° steps and interpolated linearly.

use crate::terramech::error::ParamError;
use crate::terramech::{LegGeometry, LegModel, ModelOptions, Soil};

/// The narrowest failure wedge the extension past 90° admits [deg].
pub const MIN_WEDGE_DEG: f64 = 20.0;

/// LPTPT's passive forces prepared on a grid of rake angles.
#[derive(Debug, Clone, PartialEq)]
pub struct RakeTable {
    /// α of the first entry [rad].
    first: f64,
    /// Grid step [rad].
    step: f64,
    models: Vec<LegModel>,
    /// δ [rad].
    delta: f64,
}

/// The passive forces at one rake and depth [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Passive {
    /// Draught Fd.
    pub fd: f64,
    /// Active force Fa (the paper's sign).
    pub fa: f64,
    /// Side friction Ff.
    pub ff: f64,
    /// The rake used, after the extension's limit [rad].
    pub rake: f64,
}

impl Passive {
    /// Their sum, the face's capacity P_max (≥ 0).
    pub fn total(&self) -> f64 {
        (self.fd + self.fa + self.ff).max(0.0)
    }
}

impl RakeTable {
    /// The table for this soil and leg; errors where even α = 20° has no wedge.
    pub fn new(
        soil: &Soil,
        leg: &LegGeometry,
        gravity: f64,
        options: &ModelOptions,
    ) -> Result<RakeTable, ParamError> {
        let step = 1f64.to_radians();
        let first = 20f64.to_radians();
        let limit = 180.0 - MIN_WEDGE_DEG - (soil.friction_angle + soil.soil_tool_friction).to_degrees();
        let mut models = vec![LegModel::new(soil, leg, gravity, first, options)?];
        for k in 1.. {
            let alpha = first + k as f64 * step;
            if alpha.to_degrees() > limit.max(90.0) {
                break;
            }
            match LegModel::new(soil, leg, gravity, alpha, options) {
                Ok(m) => models.push(m),
                Err(_) => break,
            }
        }
        Ok(RakeTable {
            first,
            step,
            models,
            delta: soil.soil_tool_friction,
        })
    }

    /// The largest rake in the table [rad].
    pub fn max_rake(&self) -> f64 {
        self.first + (self.models.len() - 1) as f64 * self.step
    }

    /// Fd, Fa and Ff at rake `rake` [rad], face depth `depth` [m] and normal load `load` [N].
    pub fn passive(&self, rake: f64, depth: f64, load: f64) -> Passive {
        let u = ((rake - self.first) / self.step).clamp(0.0, (self.models.len() - 1) as f64);
        let k = (u.floor() as usize).min(self.models.len().saturating_sub(2));
        let w = u - k as f64;
        let at = |m: &LegModel| m.forces(load, 0.0, depth, 0.0);
        let (a, b) = (
            at(&self.models[k]),
            at(&self.models[(k + 1).min(self.models.len() - 1)]),
        );
        let mix = |p: f64, q: f64| p + w * (q - p);
        Passive {
            fd: mix(a.draught_fd, b.draught_fd),
            fa: mix(a.active_fa, b.active_fa),
            ff: mix(a.friction_ff, b.friction_ff),
            rake: self.first + u * self.step,
        }
    }

    /// cot(α + δ) at rake `rake` [rad].
    pub fn cot_rake_delta(&self, rake: f64) -> f64 {
        1.0 / (rake + self.delta).tan()
    }
}

/// The face's mobilised force: state of the elasto-plastic element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaceState {
    /// Force on the foot along X [N] (positive: the soil behind pushes the foot forward).
    pub force: f64,
    /// Stiffness last step [N/m].
    pub stiffness: f64,
    /// The wedge's vertical reaction applied last step [N, up].
    pub vertical: f64,
}

/// What the face does this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaceForce {
    /// Force along X [N].
    pub x: f64,
    /// The wedge's vertical reaction on the foot, up [N].
    pub z: f64,
    /// The mobilised parts (same fraction of each) [N].
    pub passive: Passive,
    /// Face depth [m].
    pub depth: f64,
    /// Stored energy P²/(2 k_f) [J].
    pub energy: f64,
    /// The explicit coupling's bound k_f Δx²/2 [J].
    pub slack: f64,
}

impl FaceState {
    /// The sign of the face the element works on when the foot moves by `dx` [m]: the face
    /// that carries the force unloads along its own stiffness; an unloaded element loads the
    /// face the motion pushes into (the rear one, +1, when moving back).
    pub fn loaded_side(&self, dx: f64) -> f64 {
        if self.force != 0.0 {
            self.force.signum()
        } else if dx != 0.0 {
            -dx.signum()
        } else {
            1.0
        }
    }

    /// Advances the element by the foot's displacement (dx, dz) [m]. `geometry(s)` gives the
    /// rake [rad] and depth [m] of the face a soil force of sign `s` acts on (s > 0: the rear
    /// face), `capacity` the passive forces there and `incline` the vertical reaction per
    /// newton of horizontal force (up).
    ///
    /// The element is a spring-slider along the rails; the wedge's vertical reaction |P| v is
    /// the soil's friction on the face and acts only while it opposes the foot's vertical
    /// motion, so it never does positive work (but for the step a reversal takes, in ε).
    pub fn update(
        &mut self,
        (dx, dz): (f64, f64),
        mobilisation: f64,
        geometry: impl Fn(f64) -> (f64, f64),
        capacity: impl Fn(f64, f64) -> Passive,
        incline: impl Fn(&Passive) -> f64,
    ) -> FaceForce {
        let s = self.loaded_side(dx);
        let (rake, depth) = geometry(s);
        let mut passive = capacity(rake, depth);
        let k = passive.total() / mobilisation;
        // The step's displacement loads the element at the stiffness it had (see the nodes').
        let k_step = if self.stiffness > 0.0 { self.stiffness } else { k };
        let v = incline(&passive);
        let along = dx;
        let trial = self.force - k_step * along;
        let mut depth = depth;
        if trial.signum() != s && trial != 0.0 {
            // Unloaded past zero onto the other face: its capacity bounds the force.
            let (r, d) = geometry(-s);
            passive = capacity(r, d);
            depth = d;
        }
        let cap = passive.total();
        self.force = trial.clamp(-cap, cap);
        if k < k_step {
            // Softer: the elastic displacement P/k stays, so the energy falls with k.
            self.force *= k / k_step;
        }
        self.stiffness = k;
        let fraction = if cap > 0.0 { self.force.abs() / cap } else { 0.0 };
        // The wedge's vertical reaction is the soil's friction on the face: it acts while it
        // opposes the foot's vertical motion (a friction does no positive work).
        let previous_vertical = self.vertical;
        let reaction = self.force.abs() * v;
        let vertical = if reaction * dz <= 0.0 { reaction } else { 0.0 };
        self.vertical = vertical;

        FaceForce {
            x: self.force,
            z: vertical,
            passive: Passive {
                fd: passive.fd * fraction,
                fa: passive.fa * fraction,
                ff: passive.ff * fraction,
                rake: passive.rake,
            },
            depth,
            energy: if k > 0.0 {
                self.force * self.force / (2.0 * k)
            } else {
                0.0
            },
            // The reaction applied over this step may have met the foot moving with it.
            slack: 0.5 * k_step * along * along + (previous_vertical * dz).max(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{SoilDb, VehicleDb};
    use crate::terramech::gravity;

    // The rake past 90° (the leg leaning over the soil it pushes): at 90° the table is LPTPT's
    // own model at a 90° stepping angle; Fd rises with the rake from 60° up to the narrowest
    // admitted wedge (180° − MIN_WEDGE_DEG − φ − δ, 101.7° on the lunar soil), continuously
    // (under 1 % per tenth of a degree), and is held there beyond.
    #[test]
    fn the_face_past_90_degrees_rises_continuously_and_is_held() {
        let soil = SoilDb::builtin().get("lunar-lrv-soil").unwrap().soil.clone();
        let leg = VehicleDb::builtin().get("safer-1").unwrap().vehicle.leg;
        let (g, opts) = (gravity::MOON, ModelOptions::default());
        let t = RakeTable::new(&soil, &leg, g, &opts).unwrap();
        let fd = |deg: f64| t.passive(deg.to_radians(), 0.01, 0.6).fd;
        let model = LegModel::new(&soil, &leg, g, std::f64::consts::FRAC_PI_2, &opts).unwrap();
        let at_90 = model.forces(0.6, 0.0, 0.01, 0.0).draught_fd;
        assert!((fd(90.0) - at_90).abs() < 1e-9 * at_90, "{} vs {at_90}", fd(90.0));
        let limit = 180.0 - MIN_WEDGE_DEG - (soil.friction_angle + soil.soil_tool_friction).to_degrees();
        assert!(
            (t.max_rake().to_degrees() - limit.floor()).abs() < 1e-9,
            "{}",
            t.max_rake().to_degrees()
        );
        let mut previous = fd(60.0);
        for tenth in 601..=(limit.floor() as usize * 10) {
            let f = fd(tenth as f64 / 10.0);
            assert!(
                f >= previous && f < 1.01 * previous,
                "{tenth}: {f} after {previous}"
            );
            previous = f;
        }
        assert_eq!(fd(limit + 5.0), fd(t.max_rake().to_degrees()));
        assert!(fd(120.0) == fd(limit + 5.0), "held beyond the limit");
    }
}
