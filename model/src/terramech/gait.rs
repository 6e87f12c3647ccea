//! Gaits: how many legs carry the vehicle at once (paper section 3.1).
//!
//! Wave gait: one leg lifted at a time, so all but one in stance (duty factor β = (n − 1)/n).
//! Ripple gait: β = 2/3, two of a hexapod's six legs lifted at a time, so four in stance; on
//! n legs ⌊2n/3⌋, the fewest in stance at any instant when the n phases are spread evenly
//! over the cycle (at β n legs on average, an integer only when 3 divides n). Tripod gait
//! (and its generalisation to any even leg count): half the legs in stance (β = 1/2). The
//! six-legged duty factors 5/6, 2/3 and 1/2 are those of the project's reference notes
//! (`reference/rft-and-rovers.md`, "Walking rovers"); the walking rover lays each gait out
//! in `simulator/src/sim/rover/gait.rs`.

use std::fmt;
use std::str::FromStr;

/// A statically stable walking gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Gait {
    /// One leg lifted at a time: `legs − 1` in stance.
    Wave,
    /// Duty factor 2/3: `⌊2 legs / 3⌋` in stance (a hexapod's four).
    Ripple,
    /// Half the legs lifted at a time: `legs / 2` in stance.
    Tripod,
}

impl Gait {
    /// Every gait, in a fixed order (reports iterate it).
    pub const ALL: [Gait; 3] = [Gait::Wave, Gait::Ripple, Gait::Tripod];

    /// Number of legs in stance for a vehicle with `legs` legs.
    pub fn legs_in_stance(self, legs: u32) -> u32 {
        match self {
            Gait::Wave => legs.saturating_sub(1),
            Gait::Ripple => 2 * legs / 3,
            Gait::Tripod => legs / 2,
        }
    }

    /// Lower-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Gait::Wave => "wave",
            Gait::Ripple => "ripple",
            Gait::Tripod => "tripod",
        }
    }
}

impl fmt::Display for Gait {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Gait {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "wave" => Ok(Gait::Wave),
            "ripple" => Ok(Gait::Ripple),
            "tripod" => Ok(Gait::Tripod),
            other => Err(format!("unknown gait '{other}': allowed wave, ripple, tripod")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hexapod_has_five_four_and_three_legs_in_stance() {
        // The reference notes' six-legged gaits: duty factors 5/6, 2/3 and 1/2.
        let six: Vec<u32> = Gait::ALL.iter().map(|g| g.legs_in_stance(6)).collect();
        assert_eq!(six, [5, 4, 3]);
        // The fewest in stance at any instant elsewhere: ⌊2n/3⌋.
        let ripple: Vec<u32> = [2, 3, 4, 5, 8, 9]
            .iter()
            .map(|&n| Gait::Ripple.legs_in_stance(n))
            .collect();
        assert_eq!(ripple, [1, 2, 2, 3, 5, 6]);
    }

    #[test]
    fn every_gait_reads_back_from_its_name() {
        for g in Gait::ALL {
            assert_eq!(g.name().parse::<Gait>(), Ok(g));
            assert_eq!(g.to_string(), g.name());
        }
        let err = "gallop".parse::<Gait>().unwrap_err();
        assert!(err.contains("wave, ripple, tripod"), "{err}");
    }
}
