//! The soil's state over a run: one height field that every foot presses (so a foot that
//! steps into another's footprint finds it), the bin's clock, and each foot's own contact
//! state, addressed by [`FootId`]. Cloned with the simulation state (a checkpoint).

use super::bulldozing::Sweep;
use super::face_element::FaceState;
use super::height_field::HeightField;
use crate::sim::math::{DQuat, DVec3};

/// A foot of the robot, by its place in the robot's list of feet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FootId(pub usize);

/// The soil bin: its nodes, its clock and every foot's contact.
#[derive(Debug, Clone, PartialEq)]
pub struct SoilState {
    /// The nodes, shared by every foot.
    pub field: HeightField,
    /// Steps taken (node stamps count them; one tick a step, whatever the number of feet).
    pub step: u64,
    /// Each foot's contact, in [`FootId`] order.
    pub feet: Vec<FootContact>,
}

impl SoilState {
    /// Untouched soil of node spacing `spacing` [m] under `feet` feet.
    pub fn new(spacing: f64, feet: usize) -> SoilState {
        SoilState {
            field: HeightField::new(spacing),
            step: 0,
            feet: vec![FootContact::default(); feet],
        }
    }

    /// Advances the bin's clock: once a step, before any foot's contact.
    pub fn tick(&mut self) {
        self.step += 1;
    }

    /// Foot `id`'s contact.
    pub fn foot(&self, id: FootId) -> &FootContact {
        &self.feet[id.0]
    }
}

impl Default for SoilState {
    /// The soil of one foot at a millimetre's spacing.
    fn default() -> Self {
        SoilState::new(1e-3, 1)
    }
}

/// One foot's contact: its face element, its last pose and wrench, its energy.
#[derive(Debug, Clone, PartialEq)]
pub struct FootContact {
    /// The face element.
    pub face: FaceState,
    /// The face's depth last step [m]: where its force acted, a third of it above the edge.
    pub face_depth: f64,
    /// The face's rise per unit of its push into the soil [-] when it last pushed (its
    /// elements' direction of motion, see `face.rs`).
    pub face_rise: f64,
    /// The soil the foot moves this step (a buffer kept between steps).
    pub sweep: Sweep,
    /// The foot's pose at the last step, to measure its displacement.
    pub last_pose: Option<(DVec3, DQuat)>,
    /// The wrench applied since the last step: force [N] and moment about the foot base [N·m].
    pub last_wrench: (DVec3, DVec3),
    /// The part of `last_wrench` the nodes' shear applied.
    pub last_shear_wrench: (DVec3, DVec3),
    /// The bristles' store at the last step [J].
    pub shear_energy: f64,
    /// The sinking speed at the last step [m/s].
    pub last_sinking_speed: f64,
    /// The contact area at the last step [m²].
    pub last_contact_area: f64,
    /// The elastic store at the last step [J].
    pub elastic_energy: f64,
    /// Whether the foot touches the soil.
    pub in_contact: bool,
    /// Stances begun.
    pub stances: u32,
    /// The foot's slip displacement along X during this stance [m] (relative to the bin).
    pub stance_shear_displacement: f64,
    /// Totals since the start: work of the soil on the foot, dissipation, ε [J].
    pub totals: EnergyTotals,
}

impl Default for FootContact {
    fn default() -> Self {
        FootContact {
            face: FaceState::default(),
            face_depth: 0.0,
            face_rise: 0.0,
            sweep: Sweep::default(),
            last_pose: None,
            last_wrench: (DVec3::ZERO, DVec3::ZERO),
            last_shear_wrench: (DVec3::ZERO, DVec3::ZERO),
            shear_energy: 0.0,
            last_sinking_speed: 0.0,
            last_contact_area: 0.0,
            elastic_energy: 0.0,
            in_contact: false,
            stances: 0,
            stance_shear_displacement: 0.0,
            totals: EnergyTotals::default(),
        }
    }
}

/// Energy totals of the soil since the start of a run [J].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyTotals {
    /// Work of the soil on the foot.
    pub work: f64,
    /// Dissipated: −work − ΔE_el.
    pub dissipation: f64,
    /// Σ ε, the explicit coupling's bound.
    pub slack: f64,
}
