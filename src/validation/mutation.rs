//! G4's named self-tests: each a wrong law written into the simulated soil alone (as
//! [`LawEdits`], which the soil applies without knowing their names), with which `validate`
//! must fail.

use crate::sim::soil_contact::LawEdits;

/// A deliberate error in the simulated soil only, for the validation's discrimination gate
/// (G4): the validation must fail with each one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimMutation {
    /// K not scaled to the foot (Godbole–Alcock left out).
    UnscaledShearModulus,
    /// Bekker n × 1.1.
    BekkerExponent,
    /// The rake angle + 10°.
    RakePlus10,
    /// Janosi–Hanamoto's exponential replaced by a linear ramp to the same K.
    LinearShear,
    /// The nodes' shear pushing the sole along its motion instead of against it (the flaw of
    /// the soil before the height field): what the passivity gate (G1) must catch.
    ShearAlongMotion,
    /// The face's failure wedge twice as heavy (its law's γ doubled, the sole's untouched); an
    /// RFT face's ζ doubled (RFT's stresses go as ρ g).
    WedgeWeight,
    /// The flanks without friction (Jáky's at-rest friction and adhesion left out).
    NoFlankFriction,
    /// The face's geometry: its width across travel taken from the foot's length along it
    /// (a swapped axis; SAFER-1's face 10 mm wide instead of 12.5; a square or disc foot's
    /// unchanged).
    FaceWidthFromLength,
    /// The volume transfer: the soil the sole sweeps and excavates taken but never put down
    /// (deleted, as before the berm): of the physics gates only the volume gate sees it.
    MovedSoilLost,
    /// The excavation: none (the rate × 0), the slip sinkage then only the compaction's.
    NoExcavation,
    /// The excavation's law: κ_s z Δj_p of the whole depth removed, not of the column left
    /// (the column then goes linearly to nothing instead of decaying exponentially).
    ExcavationOfWholeDepth,
    /// The sole's discretisation: a node records its yield when the sole's edge first touches
    /// its cell (as the grid did before its nodes recorded it at their centres' passing).
    YieldAtFirstTouch,
    /// The face's direction of motion: its elements moving level along the rails whatever the
    /// foot does (as before they followed it); RFT's faces see it, the wedge's does not.
    LevelFaceMotion,
    /// The face's strips on the undisturbed surface: their depth and the profile ahead read
    /// from the surface as it was before any foot, not the deformed one (a trench or a berm
    /// unseen; the flanks unchanged). On fresh soil without a berm nothing changes: only a
    /// stroke into an earlier trench can see it.
    FaceOnUndisturbedSurface,
}

impl SimMutation {
    /// Every mutation, with the name `validate --mutate` takes.
    pub const ALL: [(SimMutation, &'static str); 14] = [
        (SimMutation::UnscaledShearModulus, "unscaled_shear_modulus"),
        (SimMutation::BekkerExponent, "bekker_exponent"),
        (SimMutation::RakePlus10, "rake_plus_10"),
        (SimMutation::LinearShear, "linear_shear"),
        (SimMutation::ShearAlongMotion, "shear_along_motion"),
        (SimMutation::WedgeWeight, "wedge_weight_x2"),
        (SimMutation::NoFlankFriction, "no_flank_friction"),
        (SimMutation::FaceWidthFromLength, "face_width_from_length"),
        (SimMutation::MovedSoilLost, "moved_soil_lost"),
        (SimMutation::NoExcavation, "no_excavation"),
        (SimMutation::ExcavationOfWholeDepth, "excavation_of_whole_depth"),
        (SimMutation::YieldAtFirstTouch, "yield_at_first_touch"),
        (SimMutation::LevelFaceMotion, "level_face_motion"),
        (
            SimMutation::FaceOnUndisturbedSurface,
            "face_on_undisturbed_surface",
        ),
    ];

    /// The mutation named `name` ([`SimMutation::ALL`]).
    pub fn parse(name: &str) -> Option<SimMutation> {
        SimMutation::ALL.iter().find(|(_, n)| *n == name).map(|(m, _)| *m)
    }

    /// The edit of the soil's laws this mutation makes.
    pub fn edits(self) -> LawEdits {
        let none = LawEdits::NONE;
        match self {
            SimMutation::UnscaledShearModulus => LawEdits {
                unscaled_shear_modulus: true,
                ..none
            },
            SimMutation::BekkerExponent => LawEdits {
                bekker_n_factor: 1.1,
                ..none
            },
            SimMutation::RakePlus10 => LawEdits {
                rake_offset: 10f64.to_radians(),
                ..none
            },
            SimMutation::LinearShear => LawEdits {
                linear_shear: true,
                ..none
            },
            SimMutation::ShearAlongMotion => LawEdits {
                shear_sign: -1.0,
                ..none
            },
            SimMutation::WedgeWeight => LawEdits {
                wedge_weight_factor: 2.0,
                ..none
            },
            SimMutation::NoFlankFriction => LawEdits {
                no_flank_friction: true,
                ..none
            },
            SimMutation::FaceWidthFromLength => LawEdits {
                face_width_from_length: true,
                ..none
            },
            SimMutation::MovedSoilLost => LawEdits {
                moved_soil_lost: true,
                ..none
            },
            SimMutation::NoExcavation => LawEdits {
                excavation_factor: 0.0,
                ..none
            },
            SimMutation::ExcavationOfWholeDepth => LawEdits {
                excavate_whole_depth: true,
                ..none
            },
            SimMutation::YieldAtFirstTouch => LawEdits {
                yield_at_first_touch: true,
                ..none
            },
            SimMutation::LevelFaceMotion => LawEdits {
                level_face_motion: true,
                ..none
            },
            SimMutation::FaceOnUndisturbedSurface => LawEdits {
                face_on_undisturbed_surface: true,
                ..none
            },
        }
    }
}
