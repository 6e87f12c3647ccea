//! The soil around the foot's sides: the leading face, its two flanks and the shank, as
//! surface elements of the foot's shape, each loaded from its own depth below the *deformed*
//! surface (the height field, footprints and trenches included). Nothing here evaluates a
//! leg-level closed form of `model/`; the tests compare with one.
//!
//! - **Leading face, strip by strip across its width**: one strip per node column the face
//!   spans (its width the part of the column's cell the face covers), its tip on the sole's
//!   leading edge there (a disc's edge is its arc), its passive force per width from the trial
//!   wedge over that column's surface ahead ([`wedge`](super::wedge)). On a flat surface under a
//!   level sole every strip is McKyes' planar wedge and the face is Reece's Fd; under a trench
//!   or against a pile it is not, and that difference is the point.
//! - **Flanks** (the foot's two sides along travel, over the foot's length): Jáky's at-rest
//!   earth pressure with adhesion, τ(s) = c_a + K₀ tan δ γ s at depth s below the surface beside
//!   the flank (Jáky 1944, K₀ = 1 − sin φ), integrated over the depth of each node row: an
//!   element per row, at its own depth.
//! - **Shank**: the leg rises from the sole's centre, inside the foot's outline, where the height
//!   field is the sole; a single-valued surface cannot stand above the foot, so the shank meets
//!   no soil and carries no force. LPTPT's Fa treats the shank as a blade buried to the sinkage
//!   (Rankine's active pressure on it): the simulated face lacks that term (Table 1: −0.03 N of
//!   1.41 N). Reported as 0, not hidden.
//!
//! ```text
//! P_max = Σ_strips w_k P_k sin(α + δ) + Σ_rows Δl (c_a s + K₀ tan δ γ s²/2) × 2 flanks
//! k_f   = P_max / j_m                           mobilised over the length j_m
//! P*    = P − k_f Δx,   |P| ≤ P_max             elasto-plastic, like a node's bristle
//! F_z   = (P / P_max) Σ_strips w_k (−P_k cos(α + δ))   the wedges' vertical reaction (up); a
//!                                               friction: applied while it opposes the foot's
//!                                               vertical motion
//! ```
//! α is the angle between the face and the soil surface on the side it pushes: 90° for a
//! vertical leg, above 90° while the leg leans over the soil it pushes (early in a stroke).
//! **Extension past 90°**: the planar wedge as it is, as long as its widest failure angle
//! 180° − α − δ − φ is at least [`MIN_WEDGE_DEG`]; steeper overhangs are held at that limit
//! (a sliver wedge is where Coulomb factors overpredict most, see `model/`'s `reece`). Below
//! 20° (the model's smallest stepping angle) the rake is held at 20°.
//!
//! Not modelled: each element's own direction of motion (the face moves as one element along
//! the rails), the McKyes–Ali side crescents (`--draught mckyes-ali-3d` changes the model's Fd,
//! not the simulated face), and the face's orientation in yaw (the rig is planar: the face is
//! across Y and pushes along X).

use super::height_field::HeightField;
use super::wedge::{Profile, WedgeFace, WedgeForce, WedgeSoil};
use crate::sim::math::DVec3;
use crate::terramech::error::ParamError;
use crate::terramech::{FootShape, LegGeometry, Soil, side_friction};

/// The narrowest failure wedge the extension past 90° admits [deg].
pub const MIN_WEDGE_DEG: f64 = 20.0;

/// The smallest rake the face takes [deg] (the analytic model's smallest stepping angle).
const MIN_RAKE_DEG: f64 = 20.0;

/// Samples of the surface ahead of a strip, at most.
const MAX_SAMPLES: usize = 160;

/// How far ahead of a strip its surface is sampled, in face depths (the flat wedge's rupture
/// reaches r = z (cot α + cot β*): cot β* ≈ 3.5 at 90° and 5.1 at 101.7° for φ = 35°,
/// δ = 20°; the surface beyond the samples is held at the last one).
const SAMPLE_DEPTHS: f64 = 8.0;

/// The face's element laws, prepared once per run.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceLaws {
    soil: WedgeSoil,
    /// K₀ tan δ of the flanks.
    k0_tan_delta: f64,
    /// 1; 0 for G4's flanks without friction.
    flank_scale: f64,
    foot: FootShape,
    /// The rake's range [rad].
    rake_min: f64,
    rake_max: f64,
}

/// The foot's sole this step, as the face needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolePose {
    /// The foot base centre [m].
    pub base: DVec3,
    /// The sole's height slope along X and Y (z = base.z + s₀ Δx + s₁ Δy).
    pub slope: [f64; 2],
    /// Half the sole's extent along X [m] (a box's, projected; a disc's radius).
    pub half_length: f64,
}

impl SolePose {
    /// The sole's height at (x, y) [m].
    pub fn z(&self, x: f64, y: f64) -> f64 {
        self.base.z + self.slope[0] * (x - self.base.x) + self.slope[1] * (y - self.base.y)
    }
}

/// The passive forces on one face at this step [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Passive {
    /// Draught Fd: the strips' horizontal force.
    pub fd: f64,
    /// Active force Fa on the shank (0, see the module docs).
    pub fa: f64,
    /// Side friction Ff on the flanks.
    pub ff: f64,
    /// The strips' vertical reaction on the foot, up.
    pub vertical: f64,
    /// The rake used, after the limits [rad].
    pub rake: f64,
    /// The face's depth below the surface ahead, averaged over its width [m].
    pub depth: f64,
}

impl Passive {
    /// Their sum, the face's capacity P_max (≥ 0).
    pub fn total(&self) -> f64 {
        (self.fd + self.fa + self.ff).max(0.0)
    }
}

impl FaceLaws {
    /// The laws for this soil and leg; errors where even α = 20° has no wedge.
    pub fn new(soil: &Soil, leg: &LegGeometry, gravity: f64) -> Result<FaceLaws, ParamError> {
        let wedge = WedgeSoil {
            unit_weight: soil.unit_weight(gravity),
            cohesion: soil.cohesion,
            adhesion: soil.adhesion,
            phi: soil.friction_angle,
            delta: soil.soil_tool_friction,
        };
        let rake_min = MIN_RAKE_DEG.to_radians();
        if WedgeFace::new(&wedge, rake_min).is_none() {
            return Err(ParamError::new(
                "friction_angle_deg",
                soil.friction_angle.to_degrees(),
                "α + δ + φ < 180° at α = 20° (a failure wedge ahead of the leg)",
            ));
        }
        let limit = 180.0 - MIN_WEDGE_DEG - (soil.friction_angle + soil.soil_tool_friction).to_degrees();
        Ok(FaceLaws {
            soil: wedge,
            k0_tan_delta: side_friction::at_rest_coefficient(soil.friction_angle)
                * soil.soil_tool_friction.tan(),
            flank_scale: 1.0,
            foot: leg.foot,
            rake_min,
            rake_max: limit.max(90.0).to_radians(),
        })
    }

    /// The laws with G4's edits: the wedge's weight scaled by `weight`, the flanks' friction
    /// off when `no_flanks` (neutral: 1, false).
    pub fn edited(mut self, weight: f64, no_flanks: bool) -> FaceLaws {
        self.soil.unit_weight *= weight;
        self.flank_scale = if no_flanks { 0.0 } else { 1.0 };
        self
    }

    /// The largest rake the face takes [rad].
    pub fn max_rake(&self) -> f64 {
        self.rake_max
    }

    /// The forces on the face a soil force of sign `side` acts on (> 0: the rear face, which
    /// pushes the foot forward), at rake `rake` [rad], on the surface of `field`.
    pub fn passive(&self, field: &HeightField, sole: &SolePose, side: f64, rake: f64) -> Passive {
        let rake = rake.clamp(self.rake_min, self.rake_max);
        let Some(face) = WedgeFace::new(&self.soil, rake) else {
            return Passive::default();
        };
        let (fd, vertical, depth) = self.strips(field, sole, side, &face);
        Passive {
            fd,
            fa: 0.0,
            ff: self.flanks(field, sole),
            vertical,
            rake,
            depth,
        }
    }

    /// Whether the node at (x, y) [m] is beyond the sole's reach (its cell's share 0; a disc's
    /// share ramps over half a spacing radially).
    fn beyond(&self, sole: &SolePose, x: f64, y: f64, h: f64) -> bool {
        match self.foot {
            FootShape::Rectangle { .. } => (x - sole.base.x).abs() >= sole.half_length + 0.5 * h,
            FootShape::Circle { radius } => {
                (x - sole.base.x).hypot(y - sole.base.y) >= radius + 0.5 * h * (1.0 + 1e-9)
            }
        }
    }

    /// Half the face's width across travel [m].
    fn half_width(&self) -> f64 {
        0.5 * self.foot.width()
    }

    /// The leading face, strip by strip: (Fd, its vertical reaction, the mean depth).
    fn strips(&self, field: &HeightField, sole: &SolePose, side: f64, face: &WedgeFace) -> (f64, f64, f64) {
        let h = field.spacing();
        let (p, hw) = (sole.base, self.half_width());
        let (mut fd, mut vertical, mut depth_sum) = (0.0, 0.0, 0.0);
        let mut buffer = [0.0; MAX_SAMPLES];
        let mut last: Option<(f64, usize, [f64; MAX_SAMPLES], WedgeForce)> = None;
        let (j0, j1) = (((p.y - hw) / h).round() as i64, ((p.y + hw) / h).round() as i64);
        for j in j0..=j1 {
            let y = j as f64 * h;
            let width = overlap(y - 0.5 * h, y + 0.5 * h, p.y - hw, p.y + hw);
            if width <= 0.0 {
                continue;
            }
            let reach = match self.foot {
                FootShape::Rectangle { .. } => sole.half_length,
                FootShape::Circle { radius } => (radius * radius - (y - p.y).powi(2)).max(0.0).sqrt(),
            };
            let x_edge = p.x - side * reach;
            let tip = sole.z(x_edge, y);
            let step = -(side.signum() as i64);
            let mut i_edge = (x_edge / h).round() as i64;
            let mut first = h + side * (x_edge - i_edge as f64 * h);
            // The first node whose cell the sole does not reach (a node exactly half a spacing
            // out may carry a rounding's share of it; a disc's edge ramps radially).
            while first <= 0.5 * h * (1.0 + 1e-9) || !self.beyond(sole, (i_edge + step) as f64 * h, y, h) {
                (i_edge, first) = (i_edge + step, first + h);
            }
            let h0 = field.surface(i_edge + step, j) - tip;
            if h0 <= 0.0 {
                continue;
            }
            let count = ((SAMPLE_DEPTHS * h0 / h).ceil() as usize + 2).min(MAX_SAMPLES);
            field.surface_row(j, i_edge + step, step, &mut buffer[..count]);
            for v in &mut buffer[..count] {
                *v -= tip;
            }
            let same = last
                .as_ref()
                .is_some_and(|(f, n, b, _)| *f == first && *n == count && b[..count] == buffer[..count]);
            let force = if same {
                last.as_ref().map(|l| l.3).unwrap_or_default()
            } else {
                let f = face.passive(&Profile {
                    first,
                    step: h,
                    heights: &buffer[..count],
                });
                last = Some((first, count, buffer, f));
                f
            };
            fd += width * force.horizontal;
            vertical += width * force.vertical;
            depth_sum += width * h0;
        }
        (fd, vertical, depth_sum / (2.0 * hw))
    }

    /// Both flanks, row by row along the foot's length: Ff [N].
    fn flanks(&self, field: &HeightField, sole: &SolePose) -> f64 {
        let h = field.spacing();
        let (p, hw) = (sole.base, self.half_width());
        // Along the sole's projection (a pitched foot's flanks are as long as its footprint).
        let half = sole.half_length;
        let s = &self.soil;
        // The first node column whose cell the sole does not reach (a node exactly half a
        // spacing out may carry a rounding's share of it).
        let sides = [
            (((p.y + hw) / h + 0.5).floor() as i64 + 1, p.y + hw),
            (((p.y - hw) / h - 0.5).ceil() as i64 - 1, p.y - hw),
        ];
        let (i0, i1) = (
            ((p.x - half) / h).round() as i64,
            ((p.x + half) / h).round() as i64,
        );
        let mut ff = 0.0;
        for (j, y_flank) in sides {
            for i in i0..=i1 {
                let x = i as f64 * h;
                let length = overlap(x - 0.5 * h, x + 0.5 * h, p.x - half, p.x + half);
                let d = field.surface(i, j) - sole.z(x, y_flank);
                if length > 0.0 && d > 0.0 {
                    ff += length * (s.adhesion * d + self.k0_tan_delta * 0.5 * s.unit_weight * d * d);
                }
            }
        }
        ff * self.flank_scale
    }
}

/// The length of [a, b] ∩ [c, d].
fn overlap(a: f64, b: f64, c: f64, d: f64) -> f64 {
    (b.min(d) - a.max(c)).max(0.0)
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
    /// The mobilised parts (same fraction of each) [N]; the depth and rake of the face.
    pub passive: Passive,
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

    /// Advances the element by the foot's displacement (dx, dz) [m]. `capacity(s)` gives the
    /// passive forces on the face a soil force of sign `s` acts on (s > 0: the rear face).
    ///
    /// The element is a spring-slider along the rails; the wedge's vertical reaction |P| v is
    /// the soil's friction on the face and acts only while it opposes the foot's vertical
    /// motion, so it never does positive work (but for the step a reversal takes, in ε).
    pub fn update(
        &mut self,
        (dx, dz): (f64, f64),
        mobilisation: f64,
        capacity: impl Fn(f64) -> Passive,
    ) -> FaceForce {
        let s = self.loaded_side(dx);
        let mut passive = capacity(s);
        let k = passive.total() / mobilisation;
        // The step's displacement loads the element at the stiffness it had (see the nodes').
        let k_step = if self.stiffness > 0.0 { self.stiffness } else { k };
        let along = dx;
        let trial = self.force - k_step * along;
        if trial.signum() != s && trial != 0.0 {
            // Unloaded past zero onto the other face: its capacity bounds the force.
            passive = capacity(-s);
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
        let reaction = fraction * passive.vertical;
        let vertical = if reaction * dz <= 0.0 { reaction } else { 0.0 };
        self.vertical = vertical;

        FaceForce {
            x: self.force,
            z: vertical,
            passive: Passive {
                fd: passive.fd * fraction,
                fa: passive.fa * fraction,
                ff: passive.ff * fraction,
                vertical,
                ..passive
            },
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
    use crate::terramech::{LegModel, ModelOptions, gravity};
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    fn soil(id: &str) -> Soil {
        SoilDb::builtin().get(id).unwrap().soil.clone()
    }

    fn leg(vehicle: &str) -> LegGeometry {
        VehicleDb::builtin().get(vehicle).unwrap().vehicle.leg
    }

    fn level(leg: &LegGeometry, depth: f64) -> SolePose {
        SolePose {
            base: DVec3::new(0.0123, -0.0041, -depth),
            slope: [0.0, 0.0],
            half_length: 0.5 * leg.foot.length(),
        }
    }

    // The flat-surface limit: a level sole at depth z in an untouched bin, at α = 90° and
    // below, carries `model/`'s Reece/McKyes Fd and side friction Ff, box and disc feet, in
    // a frictional and a cohesive soil. (The reference is the closed form; the face computes
    // neither: it searches a wedge per strip and sums rows.)
    #[test]
    fn on_a_flat_surface_the_face_is_reece_and_the_flanks_are_side_friction() {
        let disc = LegGeometry {
            foot: FootShape::Circle { radius: 0.02 },
            ..leg("safer-1")
        };
        for (soil_id, g) in [("lunar-lrv-soil", gravity::MOON), ("viking-vl1", gravity::MARS)] {
            let s = soil(soil_id);
            for l in [leg("safer-1"), disc] {
                let laws = FaceLaws::new(&s, &l, g).unwrap();
                for (deg, z) in [(90.0f64, 0.01), (70.0, 0.004), (90.0, 0.021)] {
                    let model = LegModel::new(&s, &l, g, deg.to_radians(), &ModelOptions::default()).unwrap();
                    let want = model.forces(1.0, 0.0, z, 0.0);
                    let field = HeightField::new(1e-3);
                    let side = if z < 0.005 { -1.0 } else { 1.0 };
                    let got = laws.passive(&field, &level(&l, z), side, deg.to_radians());
                    let tag = format!("{soil_id}, {}, {deg}°, z {z}, side {side}", l.foot.name());
                    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
                    assert!(
                        rel(got.fd, want.draught_fd) < 1e-6,
                        "{tag}: Fd {} vs {}",
                        got.fd,
                        want.draught_fd
                    );
                    assert!(
                        rel(got.ff, want.friction_ff) < 1e-9,
                        "{tag}: Ff {} vs {}",
                        got.ff,
                        want.friction_ff
                    );
                    assert!(rel(got.depth, z) < 1e-12, "{tag}: depth {}", got.depth);
                    let cot = 1.0 / (deg.to_radians() + s.soil_tool_friction).tan();
                    assert!(rel(got.vertical, -got.fd * cot) < 1e-9, "{tag}: vertical");
                }
            }
        }
    }

    // A pitched sole: each face's strips are as deep as its own edge. Sloping down towards −X,
    // the rear face (s > 0) is the deeper by the slope times half the length, the front one
    // the shallower, each Reece at its own depth; a sole pitched the other way swaps them.
    #[test]
    fn each_face_is_as_deep_as_its_own_edge() {
        let (s, l, g) = (soil("viking-vl1"), leg("safer-1"), gravity::MARS);
        let laws = FaceLaws::new(&s, &l, g).unwrap();
        let model = LegModel::new(&s, &l, g, FRAC_PI_2, &ModelOptions::default()).unwrap();
        let field = HeightField::new(0.5e-3);
        let (z, slope) = (0.008, 0.1);
        for sign in [1.0, -1.0] {
            let sole = SolePose {
                slope: [sign * slope, 0.0],
                ..level(&l, z)
            };
            for side in [1.0, -1.0] {
                let edge = z + sign * side * slope * sole.half_length;
                let want = model.forces(1.0, 0.0, edge, 0.0).draught_fd;
                let got = laws.passive(&field, &sole, side, FRAC_PI_2);
                assert!(
                    (got.fd / want - 1.0).abs() < 1e-6,
                    "pitch {sign}, side {side}: {} vs {want} at {edge}",
                    got.fd
                );
                assert!((got.depth - edge).abs() < 1e-12);
            }
        }
    }

    /// A field whose surface at x < `x_max` is at `level(y)` [m] above the undisturbed one (a
    /// trench below 0, a pile above).
    fn shaped(h: f64, x_max: f64, level: impl Fn(f64) -> f64) -> HeightField {
        let mut f = HeightField::new(h);
        let i = |x: f64| (x / h).round() as i64;
        f.for_each_mut(i(-0.2)..=i(x_max), i(-0.1)..=i(0.1), |nx, ny, n| {
            if nx < x_max {
                n.plastic = -level(ny);
            }
        });
        f
    }

    // The face feels the actual surface: a trench ahead under half the face's width (its
    // floor 8 mm down, 2 mm below the 10 mm deep edge; its side a 2 mm ramp) takes about half
    // the draught away, a 3 mm pile ahead over the whole width raises it, a pile beyond the
    // rupture's reach changes nothing, and halving the node spacing (and with it the strips)
    // changes Fd in the trench by under 1 %.
    #[test]
    fn a_trench_lowers_and_a_pile_raises_the_draught_and_the_strips_converge() {
        let (s, l, g) = (soil("lunar-lrv-soil"), leg("safer-1"), gravity::MOON);
        let laws = FaceLaws::new(&s, &l, g).unwrap();
        let sole = level(&l, 0.01);
        let x_edge = sole.base.x - sole.half_length;
        let fd = |f: &HeightField| laws.passive(f, &sole, 1.0, FRAC_PI_2).fd;
        let flat = fd(&HeightField::new(1e-3));
        let y0 = sole.base.y;
        let trench = |h: f64| {
            fd(&shaped(h, x_edge, |y| {
                -0.008 * ((y - y0) / 0.002).clamp(0.0, 1.0)
            }))
        };
        let (coarse, fine) = (trench(1e-3), trench(0.5e-3));
        assert!(coarse > 0.5 * flat && coarse < 0.72 * flat, "{coarse} of {flat}");
        assert!((coarse / fine - 1.0).abs() < 0.01, "{coarse} vs {fine}");
        let pile = fd(&shaped(1e-3, x_edge, |_| 0.003));
        assert!(pile > 1.2 * flat, "{pile} vs {flat}");
        let far = fd(&shaped(1e-3, x_edge - 0.15, |_| 0.003));
        assert!((far / flat - 1.0).abs() < 1e-9, "{far} vs {flat}");
    }

    // The rake past 90° (the leg leaning over the soil it pushes): Fd rises with the rake from
    // 60° up to the narrowest admitted wedge (180° − MIN_WEDGE_DEG − φ − δ, 101.7° on the lunar
    // soil), continuously (under 1 % per tenth of a degree), and is held there beyond.
    #[test]
    fn the_face_past_90_degrees_rises_continuously_and_is_held() {
        let (s, l, g) = (soil("lunar-lrv-soil"), leg("safer-1"), gravity::MOON);
        let laws = FaceLaws::new(&s, &l, g).unwrap();
        let field = HeightField::new(1e-3);
        let fd = |deg: f64| laws.passive(&field, &level(&l, 0.01), 1.0, deg.to_radians()).fd;
        let limit = 180.0 - MIN_WEDGE_DEG - (s.friction_angle + s.soil_tool_friction).to_degrees();
        assert!((laws.max_rake().to_degrees() - limit).abs() < 1e-9);
        let mut previous = fd(60.0);
        for tenth in 601..=(limit.floor() as usize * 10) {
            let f = fd(tenth as f64 / 10.0);
            assert!(
                f >= previous && f < 1.01 * previous,
                "{tenth}: {f} after {previous}"
            );
            previous = f;
        }
        assert_eq!(fd(limit + 5.0), fd(120.0), "held beyond the limit");
        assert_eq!(fd(10.0), fd(MIN_RAKE_DEG), "held below 20°");
    }

    proptest! {
        // Passivity of the face alone, under any motion and any capacity history (a face
        // whose depth and surface change from step to step): the work its force does on the
        // foot, the force of each step applied over the next displacement, never exceeds the
        // energy it stores plus the coupling's bound Σ slack.
        #[test]
        fn the_face_never_returns_more_than_it_stored(
            steps in proptest::collection::vec(
                (-2e-4f64..2e-4, -1e-4f64..1e-4, 0.0f64..3.0, 0.0f64..3.0, -1.0f64..0.5), 1..300),
        ) {
            let mut face = FaceState::default();
            let (mut work, mut slack, mut prev) = (0.0, 0.0, (0.0, 0.0));
            for (dx, dz, rear, front, incline) in steps {
                work += prev.0 * dx + prev.1 * dz;
                let capacity = |s: f64| {
                    let fd = if s > 0.0 { rear } else { front };
                    Passive { fd, vertical: incline * fd, depth: 0.01, ..Passive::default() }
                };
                let out = face.update((dx, dz), 2e-3, capacity);
                slack += out.slack;
                prev = (out.x, out.z);
                prop_assert!(work + out.energy <= slack + 1e-12, "{work} + {} > {slack}", out.energy);
            }
        }
    }
}
