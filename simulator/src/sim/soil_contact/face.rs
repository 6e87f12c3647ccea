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
//! **Direction of motion**: the face moves as one rigid element, each of its elements as the
//! point its force acts at (a third of its depth above the sole's edge) moves relative to the
//! soil, rising r per unit of its push into the soil. r follows the point's displacement over
//! about the last mobilisation length j_m of push ([`follow_rise`]: the soil's stress ahead of
//! a face responds to its motion over the displacement that mobilises it, not step by step;
//! at slip 0.5 the rig's servo moves the foot by ±3 µm a step vertically against 31 µm of
//! push, and a capacity jittering with it lowered the elasto-plastic element's mean by 0.5 %),
//! while it pushes faster than [`MIN_PUSH_SPEED`]; it is kept while it does not (an element at
//! rest has no direction) and forgotten while the face is out of the soil (no depth). RFT's
//! stresses depend on it (the 3-D law's face carries nothing once it moves away from its own
//! normal, r < −tan α: it trails); the trial wedge's mechanism is Coulomb's for a horizontal
//! push (a tilt of the motion does not enter it).
//!
//! Not modelled: the McKyes–Ali side crescents (`--draught mckyes-ali-3d` changes the model's Fd,
//! not the simulated face), and the face's orientation in yaw (the rig is planar: the face is
//! across Y and pushes along X).

use super::height_field::{HeightField, TileMemo};
use super::rft_face::{Rft3dElements, RftStrip, StripLaw};
use super::wedge::{Profile, WedgeFace, WedgeForce, WedgeSoil};
use crate::sim::math::DVec3;
use crate::terramech::error::ParamError;
use crate::terramech::{FootShape, LegGeometry, Soil, side_friction};

/// The narrowest failure wedge the extension past 90° admits [deg].
pub const MIN_WEDGE_DEG: f64 = 20.0;

/// The push into the soil [m/s] below which the face keeps the direction of motion it last had
/// (a face at rest, or moving only vertically, has none of its own).
pub const MIN_PUSH_SPEED: f64 = 1e-4;

/// The largest rise per unit of push the face takes (84° from the horizontal).
const MAX_RISE: f64 = 10.0;

/// The face's rise per unit of push [-] after a step that pushed it `push` [m] (> 0) into the
/// soil and raised it `dz` [m]: the step's own rise dz / push weighted by push / j_m (at most
/// 1), so that the direction is the motion's over about the last mobilisation length
/// `mobilisation` [m] of push (module docs), bounded to ±[`MAX_RISE`].
pub fn follow_rise(rise: f64, push: f64, dz: f64, mobilisation: f64) -> f64 {
    let w = (push / mobilisation).min(1.0);
    (rise + w * (dz / push - rise)).clamp(-MAX_RISE, MAX_RISE)
}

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
    /// Half the leading face's width across travel [m]: the foot's (half its length for G4's
    /// face laid across the foot's length, a swapped axis).
    half_width: f64,
    /// The rake's range [rad].
    rake_min: f64,
    rake_max: f64,
    /// The leading face's element law.
    law: FaceLaw,
    /// G4's strips reading the undisturbed surface ([`LawEdits::face_on_undisturbed_surface`](super::LawEdits)).
    undisturbed: bool,
}

/// The leading face's element law.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum FaceLaw {
    /// The trial wedge over the surface ahead, strip by strip, with Jáky's flanks: every soil.
    #[default]
    Wedge,
    /// Resistive force theory (Li, Zhang & Goldman 2013) on each strip's face element, from
    /// its depth below the surface beside it; no flank term (the planar law has none): dry
    /// cohesionless media. `zeta` is the medium's scaling at the run's gravity [N/m³].
    Rft {
        /// ζ [N/m³].
        zeta: f64,
    },
    /// Resistive force theory in three dimensions (Agarwal, Goldman & Kamrin 2023, `model/`'s
    /// [`rft3d`](crate::terramech::rft3d)) on each strip's face element and on the flanks'
    /// elements row by row, each from its own depth below the surface beside it: dry
    /// cohesionless media ([`rft_face`](super::rft_face)).
    Rft3d {
        /// ξ_n at the run's gravity [N/m³].
        xi: f64,
        /// The leg's surface friction tan δ.
        mu_s: f64,
    },
}

impl FaceLaw {
    /// The law a scenario names (`[soil] face_law`): RFT with ζ under Earth's gravity
    /// `zeta_earth` [N/m³] scaled to `gravity` [m/s²] (an assumption, see `model/`'s
    /// `rft_leg::zeta_at`); the wedge without one.
    pub fn rft_or_wedge(zeta_earth: Option<f64>, gravity: f64) -> FaceLaw {
        match zeta_earth {
            Some(z) => FaceLaw::Rft {
                zeta: crate::terramech::rft_leg::zeta_at(z, gravity),
            },
            None => FaceLaw::Wedge,
        }
    }

    /// The 3-D law for `soil` at `gravity` [m/s²]: ξ_n from its density and tan φ, the leg's
    /// surface friction its tan δ.
    pub fn rft3d(soil: &Soil, gravity: f64) -> FaceLaw {
        FaceLaw::Rft3d {
            xi: crate::terramech::rft3d::xi_n(soil.bulk_density, soil.friction_angle.tan(), gravity),
            mu_s: soil.soil_tool_friction.tan(),
        }
    }
}

/// One strip of the leading face: a node column the face spans.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Strip {
    /// The part of the column's cell the face covers [m].
    pub width: f64,
    /// The column.
    pub j: i64,
    /// The first node along the row beyond the sole's reach, and the row's direction away
    /// from the foot (±1).
    pub beyond: i64,
    pub step: i64,
    /// The distance from the sole's edge to that node [m].
    pub first: f64,
    /// The sole's height at its edge [m].
    pub tip: f64,
    /// The face's depth: the surface at that node above the edge [m], > 0.
    pub depth: f64,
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
            half_width: 0.5 * leg.foot.width(),
            rake_min,
            rake_max: limit.max(90.0).to_radians(),
            law: FaceLaw::Wedge,
            undisturbed: false,
        })
    }

    /// The laws with G4's edits: the wedge's weight (an RFT face's ζ) scaled by `weight`, the
    /// flanks' friction off when `no_flanks`, the face as wide as the foot is long when
    /// `width_from_length` (neutral: 1, false, false).
    pub fn edited(mut self, weight: f64, no_flanks: bool, width_from_length: bool) -> FaceLaws {
        self.soil.unit_weight *= weight;
        if width_from_length {
            self.half_width = 0.5 * self.foot.length();
        }
        // An RFT face's stresses go as the medium's weight ρ g: ζ takes the same factor.
        match &mut self.law {
            FaceLaw::Rft { zeta } => *zeta *= weight,
            FaceLaw::Rft3d { xi, .. } => *xi *= weight,
            FaceLaw::Wedge => {}
        }
        self.flank_scale = if no_flanks { 0.0 } else { 1.0 };
        self
    }

    /// The laws with G4's strips reading their depth and profile from the undisturbed surface
    /// when `undisturbed` (neutral: false).
    pub fn on_undisturbed_surface(mut self, undisturbed: bool) -> FaceLaws {
        self.undisturbed = undisturbed;
        self
    }

    /// The largest rake the face takes [rad].
    pub fn max_rake(&self) -> f64 {
        self.rake_max
    }

    /// The forces on the face a soil force of sign `side` acts on (> 0: the rear face, which
    /// pushes the foot forward), at rake `rake` [rad], on the surface of `field`, the face
    /// rising by `rise` [-] per unit of its push into the soil (< 0: sinking as it pushes; the
    /// RFT laws' direction of motion; the trial wedge's mechanism is a horizontal push's).
    pub fn passive(&self, field: &HeightField, sole: &SolePose, side: f64, rake: f64, rise: f64) -> Passive {
        let rake = rake.clamp(self.rake_min, self.rake_max);
        let ((fd, vertical, depth), ff) = match self.law {
            FaceLaw::Wedge => {
                let Some(face) = WedgeFace::new(&self.soil, rake) else {
                    return Passive::default();
                };
                (self.strips(field, sole, side, &face), self.flanks(field, sole))
            }
            // The planar law has no stress on the flanks, parallel to the motion.
            FaceLaw::Rft { zeta } => (
                self.rft_strips(field, sole, side, RftStrip::new(zeta, rake, rise)),
                0.0,
            ),
            FaceLaw::Rft3d { xi, mu_s } => {
                let law = Rft3dElements {
                    xi,
                    mu_s,
                    side,
                    rake,
                    rise,
                };
                let (fd, vertical, depth) = self.rft_strips(field, sole, side, law);
                let (ff, flanks_vertical) = self.rft3d_flanks(field, sole, &law);
                ((fd, vertical + flanks_vertical, depth), ff)
            }
        };
        Passive {
            fd,
            fa: 0.0,
            ff,
            vertical,
            rake,
            depth,
        }
    }

    /// The laws with the face's element law `law` (default: the trial wedge).
    pub fn with_law(mut self, law: FaceLaw) -> FaceLaws {
        self.law = law;
        self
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
        self.half_width
    }

    /// The leading face's strips, one per node column it spans: `f` gets each (module docs).
    fn for_each_strip(&self, field: &HeightField, sole: &SolePose, side: f64, mut f: impl FnMut(&Strip)) {
        let h = field.spacing();
        let (p, hw) = (sole.base, self.half_width());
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
            let surface = if self.undisturbed {
                0.0
            } else {
                field.surface(i_edge + step, j)
            };
            let depth = surface - tip;
            if depth > 0.0 {
                f(&Strip {
                    width,
                    j,
                    beyond: i_edge + step,
                    step,
                    first,
                    tip,
                    depth,
                });
            }
        }
    }

    /// The leading face by the trial wedge, strip by strip: (Fd, its vertical reaction, the
    /// mean depth).
    fn strips(&self, field: &HeightField, sole: &SolePose, side: f64, face: &WedgeFace) -> (f64, f64, f64) {
        let h = field.spacing();
        let (mut fd, mut vertical, mut depth_sum) = (0.0, 0.0, 0.0);
        let mut buffer = [0.0; MAX_SAMPLES];
        let mut last: Option<(f64, usize, [f64; MAX_SAMPLES], WedgeForce)> = None;
        let mut tiles = TileMemo::default();
        self.for_each_strip(field, sole, side, |st| {
            let count = ((SAMPLE_DEPTHS * st.depth / h).ceil() as usize + 2).min(MAX_SAMPLES);
            if self.undisturbed {
                buffer[..count].fill(0.0);
            } else {
                field.surface_row_memo(&mut tiles, st.j, st.beyond, st.step, &mut buffer[..count]);
            }
            for v in &mut buffer[..count] {
                *v -= st.tip;
            }
            let first = st.first;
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
            fd += st.width * force.horizontal;
            vertical += st.width * force.vertical;
            depth_sum += st.width * st.depth;
        });
        (fd, vertical, depth_sum / (2.0 * self.half_width()))
    }

    /// The leading face by RFT, strip by strip ([`rft_face`](super::rft_face)): (Fd, its
    /// vertical reaction up, the mean depth).
    fn rft_strips(
        &self,
        field: &HeightField,
        sole: &SolePose,
        side: f64,
        law: impl StripLaw,
    ) -> (f64, f64, f64) {
        let (mut fd, mut vertical, mut depth_sum) = (0.0, 0.0, 0.0);
        self.for_each_strip(field, sole, side, |st| {
            let (x, z) = law.force(st.width, st.depth);
            fd += x;
            vertical += z;
            depth_sum += st.width * st.depth;
        });
        (fd, vertical, depth_sum / (2.0 * self.half_width()))
    }

    /// Both flanks, row by row along the foot's length: Ff [N].
    fn flanks(&self, field: &HeightField, sole: &SolePose) -> f64 {
        let s = &self.soil;
        let mut ff = 0.0;
        self.for_each_flank_cell(field, sole, |length, d, _| {
            ff += length * (s.adhesion * d + self.k0_tan_delta * 0.5 * s.unit_weight * d * d);
        });
        ff * self.flank_scale
    }

    /// Both flanks by 3-D RFT, row by row: (their drag along the face's push, their lift) [N].
    fn rft3d_flanks(&self, field: &HeightField, sole: &SolePose, law: &Rft3dElements) -> (f64, f64) {
        let (mut ff, mut vertical) = (0.0, 0.0);
        self.for_each_flank_cell(field, sole, |length, d, outward| {
            let (x, z) = law.flank(outward, d);
            ff += length * x;
            vertical += length * z;
        });
        (ff * self.flank_scale, vertical * self.flank_scale)
    }

    /// Each flank cell beside the sole, along the sole's projection (a pitched foot's flanks
    /// are as long as its footprint): `f(length along travel, depth below the surface beside
    /// it, the flank's outward side ±1 in Y)`, for the cells below the surface.
    fn for_each_flank_cell(&self, field: &HeightField, sole: &SolePose, mut f: impl FnMut(f64, f64, f64)) {
        let h = field.spacing();
        let (p, hw) = (sole.base, self.half_width());
        let half = sole.half_length;
        // The first node column whose cell the sole does not reach (a node exactly half a
        // spacing out may carry a rounding's share of it).
        let sides = [
            (((p.y + hw) / h + 0.5).floor() as i64 + 1, p.y + hw, 1.0),
            (((p.y - hw) / h - 0.5).ceil() as i64 - 1, p.y - hw, -1.0),
        ];
        let (i0, i1) = (
            ((p.x - half) / h).round() as i64,
            ((p.x + half) / h).round() as i64,
        );
        for (j, y_flank, outward) in sides {
            for i in i0..=i1 {
                let x = i as f64 * h;
                let length = overlap(x - 0.5 * h, x + 0.5 * h, p.x - half, p.x + half);
                let d = field.surface(i, j) - sole.z(x, y_flank);
                if length > 0.0 && d > 0.0 {
                    f(length, d, outward);
                }
            }
        }
    }
}

/// The length of [a, b] ∩ [c, d].
fn overlap(a: f64, b: f64, c: f64, d: f64) -> f64 {
    (b.min(d) - a.max(c)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{SoilDb, VehicleDb};
    use crate::terramech::{LegModel, ModelOptions, gravity};
    use std::f64::consts::FRAC_PI_2;

    // The face's direction of motion follows the push over about the mobilisation length: a
    // steady rise r* is reached to e⁻⁵ after five mobilisation lengths of push whatever the
    // steps (the weight is the push's, not the step count's), it never leaves the range
    // between where it started and r*, and a push longer than j_m takes the step's own rise.
    #[test]
    fn the_rise_follows_the_push_over_the_mobilisation_length() {
        let jm = 5e-4;
        for step in [1e-6f64, 3e-5, 2e-4] {
            let (mut r, target) = (0.3, -0.12);
            let steps = (5.0 * jm / step).ceil() as usize;
            for _ in 0..steps {
                r = follow_rise(r, step, target * step, jm);
                assert!((target..=0.3).contains(&r), "{step}: {r}");
            }
            assert!((r - target).abs() < 0.43 * (-5.0f64).exp() * 1.1, "{step}: {r}");
        }
        assert!((follow_rise(0.3, 2.0 * jm, -0.2 * jm, jm) + 0.1).abs() < 1e-12);
        assert_eq!(follow_rise(0.0, 1e-6, -1.0, jm), -10.0);
        assert_eq!(follow_rise(0.0, 1e-6, 1.0, jm), 10.0);
    }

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
                    let got = laws.passive(&field, &level(&l, z), side, deg.to_radians(), 0.0);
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
                let got = laws.passive(&field, &sole, side, FRAC_PI_2, 0.0);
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
        let fd = |f: &HeightField| laws.passive(f, &sole, 1.0, FRAC_PI_2, 0.0).fd;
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

    // G4's face on the undisturbed surface: in a trench whose floor is 6 mm below the surface
    // (the whole width, ahead of a sole 10 mm down) the face carries Reece's Fd at 4 mm; with
    // the edit, Reece's at the whole 10 mm, as on fresh soil; on fresh soil the edit changes
    // nothing. The flanks read the surface beside the foot either way.
    #[test]
    fn the_undisturbed_surface_edit_makes_the_face_blind_to_a_trench() {
        let (s, l, g) = (soil("lunar-lrv-soil"), leg("safer-1"), gravity::MOON);
        let laws = FaceLaws::new(&s, &l, g).unwrap();
        let blind = laws.clone().on_undisturbed_surface(true);
        let model = LegModel::new(&s, &l, g, FRAC_PI_2, &ModelOptions::default()).unwrap();
        let reece = |z: f64| model.forces(1.0, 0.0, z, 0.0).draught_fd;
        let sole = level(&l, 0.01);
        let x_edge = sole.base.x - sole.half_length;
        let trench = shaped(1e-3, x_edge, |_| -0.006);
        let fresh = HeightField::new(1e-3);
        let fd = |laws: &FaceLaws, f: &HeightField| laws.passive(f, &sole, 1.0, FRAC_PI_2, 0.0);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        let (seen, unseen) = (fd(&laws, &trench), fd(&blind, &trench));
        assert!(
            rel(seen.fd, reece(0.004)) < 1e-6,
            "{} vs {}",
            seen.fd,
            reece(0.004)
        );
        assert!(rel(seen.depth, 0.004) < 1e-9, "{}", seen.depth);
        assert!(
            rel(unseen.fd, reece(0.01)) < 1e-6,
            "{} vs {}",
            unseen.fd,
            reece(0.01)
        );
        assert!(rel(unseen.depth, 0.01) < 1e-9, "{}", unseen.depth);
        assert_eq!(unseen.ff, seen.ff);
        assert_eq!(fd(&blind, &fresh), fd(&laws, &fresh));
        // Far from the bin's origin, where the node mirrored through it lies outside the
        // trench, the strip still takes its depth from the node just beyond its own edge.
        let far = SolePose {
            base: DVec3::new(0.3, sole.base.y, sole.base.z),
            ..sole
        };
        let far_trench = shaped(1e-3, 0.3 - sole.half_length, |_| -0.006);
        let got = laws.passive(&far_trench, &far, 1.0, FRAC_PI_2, 0.0);
        assert!(rel(got.depth, 0.004) < 1e-9, "{}", got.depth);
    }

    // The rake past 90° (the leg leaning over the soil it pushes): Fd rises with the rake from
    // 60° up to the narrowest admitted wedge (180° − MIN_WEDGE_DEG − φ − δ, 101.7° on the lunar
    // soil), continuously (under 1 % per tenth of a degree), and is held there beyond.
    #[test]
    fn the_face_past_90_degrees_rises_continuously_and_is_held() {
        let (s, l, g) = (soil("lunar-lrv-soil"), leg("safer-1"), gravity::MOON);
        let laws = FaceLaws::new(&s, &l, g).unwrap();
        let field = HeightField::new(1e-3);
        let fd = |deg: f64| {
            laws.passive(&field, &level(&l, 0.01), 1.0, deg.to_radians(), 0.0)
                .fd
        };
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
}
