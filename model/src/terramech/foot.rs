//! Foot and lower-leg geometry: the shapes the soil laws integrate over.

use super::error::{ParamError, check_positive};

/// The foot's contact patch with the soil. Travel (the stroke direction) is along `length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FootShape {
    /// A flat rectangle, `length` along travel and `width` across it [m], both > 0.
    Rectangle {
        /// Dimension along travel [m].
        length: f64,
        /// Dimension across travel [m].
        width: f64,
    },
    /// A flat disc of `radius` [m], > 0.
    Circle {
        /// Radius [m].
        radius: f64,
    },
}

impl FootShape {
    /// Contact area A [m²].
    pub fn area(&self) -> f64 {
        match *self {
            FootShape::Rectangle { length, width } => length * width,
            FootShape::Circle { radius } => std::f64::consts::PI * radius * radius,
        }
    }

    /// Extent along travel [m]: `l` of eq. 7 for a rectangle, the diameter for a disc.
    pub fn length(&self) -> f64 {
        match *self {
            FootShape::Rectangle { length, .. } => length,
            FootShape::Circle { radius } => 2.0 * radius,
        }
    }

    /// Extent across travel [m]: the width of the face that cuts the soil (Reece's `w`).
    pub fn width(&self) -> f64 {
        match *self {
            FootShape::Rectangle { width, .. } => width,
            FootShape::Circle { radius } => 2.0 * radius,
        }
    }

    /// Bekker's `b` [m]: the smaller dimension of a rectangle, the radius of a disc (paper, eq. 8).
    pub fn bekker_b(&self) -> f64 {
        match *self {
            FootShape::Rectangle { length, width } => length.min(width),
            FootShape::Circle { radius } => radius,
        }
    }

    /// Short name used in reports: `rectangle` or `circle`.
    pub fn name(&self) -> &'static str {
        match self {
            FootShape::Rectangle { .. } => "rectangle",
            FootShape::Circle { .. } => "circle",
        }
    }

    /// The same shape with every length multiplied by `s` (> 0).
    pub fn scaled(&self, s: f64) -> FootShape {
        match *self {
            FootShape::Rectangle { length, width } => FootShape::Rectangle {
                length: length * s,
                width: width * s,
            },
            FootShape::Circle { radius } => FootShape::Circle { radius: radius * s },
        }
    }

    /// Checks the dimensions are finite and positive.
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            FootShape::Rectangle { length, width } => {
                check_positive("foot_length_m", length)?;
                check_positive("foot_width_m", width)
            }
            FootShape::Circle { radius } => check_positive("foot_radius_m", radius),
        }
    }
}

/// What of the leg meets the soil: the foot, and the shank above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// The foot's contact patch.
    pub foot: FootShape,
    /// Width of the leg shank across travel [m], > 0. The active force acts on the shank's
    /// trailing face (see [`super::rankine`]).
    pub leg_width: f64,
}

impl LegGeometry {
    /// Checks every dimension.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.foot.validate()?;
        check_positive("leg_width_m", self.leg_width)
    }

    /// The same leg with every length multiplied by `s`.
    pub fn scaled(&self, s: f64) -> LegGeometry {
        LegGeometry {
            foot: self.foot.scaled(s),
            leg_width: self.leg_width * s,
        }
    }
}
