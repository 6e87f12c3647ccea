//! Gaits: how many legs carry the vehicle at once (paper section 3.1).
//!
//! Wave gait: one leg lifted at a time, so all but one in stance. Tripod gait (and its
//! generalisation to any even leg count): half the legs in stance.

use std::fmt;
use std::str::FromStr;

/// A statically stable walking gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Gait {
    /// One leg lifted at a time: `legs − 1` in stance.
    Wave,
    /// Half the legs lifted at a time: `legs / 2` in stance.
    Tripod,
}

impl Gait {
    /// Every gait, in a fixed order (reports iterate it).
    pub const ALL: [Gait; 2] = [Gait::Wave, Gait::Tripod];

    /// Number of legs in stance for a vehicle with `legs` legs.
    pub fn legs_in_stance(self, legs: u32) -> u32 {
        match self {
            Gait::Wave => legs.saturating_sub(1),
            Gait::Tripod => legs / 2,
        }
    }

    /// Lower-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Gait::Wave => "wave",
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
            "tripod" => Ok(Gait::Tripod),
            other => Err(format!("unknown gait '{other}': allowed wave, tripod")),
        }
    }
}
