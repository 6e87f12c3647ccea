//! The soil's contact geometry as a URDF's collisions give it, for the testbed's one foot and
//! each of a rover's: the foot link's first collision (a box: a rectangle `size.x` along travel
//! × `size.y` across; a cylinder along Z: a disc) and the shank link's (its width across travel,
//! a box's `size.y` or a cylinder's diameter). Never the visuals, which may draw something else.

use anyhow::{Context, bail};

use crate::terramech::{FootShape, LegGeometry};

/// The geometry the soil's elements are sampled from, read from the collisions of `foot` and
/// `shank` in `robot` (named `source` in errors). Errors name the link that lacks a collision
/// the soil can read, or whose collision is rotated (the sole is level in the link's frame).
pub fn read(source: &str, robot: &urdf_rs::Robot, foot: &str, shank: &str) -> anyhow::Result<LegGeometry> {
    let first = |name: &str| {
        let link = robot.links.iter().find(|l| l.name == name);
        let c = link.and_then(|l| l.collision.first()).with_context(|| {
            format!("{source}: link '{name}' has no <collision>; the soil's elements are sampled from it")
        })?;
        if c.origin.rpy.0 != [0.0; 3] {
            bail!(
                "{source}: link '{name}' has a rotated <collision> (rpy {:?}); allowed: rpy 0 (the sole level in the link's frame)",
                c.origin.rpy.0
            );
        }
        Ok(c)
    };
    let unreadable = |name: &str, g: &urdf_rs::Geometry| {
        anyhow::anyhow!("{source}: link '{name}' has a <collision> {g:?}; allowed: a box or a cylinder")
    };
    let foot = match &first(foot)?.geometry {
        urdf_rs::Geometry::Box { size } => FootShape::Rectangle {
            length: size.0[0],
            width: size.0[1],
        },
        urdf_rs::Geometry::Cylinder { radius, .. } => FootShape::Circle { radius: *radius },
        g => return Err(unreadable(foot, g)),
    };
    let leg_width = match &first(shank)?.geometry {
        urdf_rs::Geometry::Box { size } => size.0[1],
        urdf_rs::Geometry::Cylinder { radius, .. } => 2.0 * radius,
        g => return Err(unreadable(shank, g)),
    };
    Ok(LegGeometry { foot, leg_width })
}

/// Refuses a soil model built for `model`'s foot and shank where the URDF's collisions give
/// `urdf` (named `source`), naming both rather than running on the wrong one; `hint`, if not
/// empty, says how to mend it.
pub fn require(source: &str, urdf: &LegGeometry, model: &LegGeometry, hint: &str) -> anyhow::Result<()> {
    if urdf != model {
        let hint = if hint.is_empty() {
            String::new()
        } else {
            format!("; {hint}")
        };
        bail!(
            "{source}: the soil contact's foot {:?} and shank {} m are not the URDF's <collision> ({:?}, shank {} m){hint}",
            model.foot,
            model.leg_width,
            urdf.foot,
            urdf.leg_width
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(foot: &str, foot_rpy: &str, shank: &str) -> urdf_rs::Robot {
        let link = |name: &str, g: &str, rpy: &str| {
            format!(
                "<link name=\"{name}\"><visual><geometry><box size=\"0.05 0.05 0.05\"/></geometry></visual>\
                 <collision><origin xyz=\"0 0 0.001\" rpy=\"{rpy}\"/><geometry>{g}</geometry></collision></link>"
            )
        };
        let text = format!(
            "<robot name=\"r\">{}{}</robot>",
            link("f", foot, foot_rpy),
            link("s", shank, "0 0 0")
        );
        urdf_rs::read_from_string(&text).unwrap()
    }

    // A box foot is its length along travel and width across, a cylinder a disc of its
    // radius; the shank a box's width across travel or a cylinder's diameter; the visual
    // (a 50 mm cube) is never read.
    #[test]
    fn the_collisions_give_the_foot_and_the_shank() {
        let r = robot(
            "<box size=\"0.01 0.0125 0.003\"/>",
            "0 0 0",
            "<cylinder radius=\"0.0015\" length=\"0.1\"/>",
        );
        let g = read("t", &r, "f", "s").unwrap();
        assert_eq!(
            g.foot,
            FootShape::Rectangle {
                length: 0.01,
                width: 0.0125
            }
        );
        assert_eq!(g.leg_width, 0.003);
        let r = robot(
            "<cylinder radius=\"0.008\" length=\"0.003\"/>",
            "0 0 0",
            "<box size=\"0.004 0.002 0.1\"/>",
        );
        let g = read("t", &r, "f", "s").unwrap();
        assert_eq!(g.foot, FootShape::Circle { radius: 0.008 });
        assert_eq!(g.leg_width, 0.002);
    }

    // Refused, naming the link: a rotated collision, a sphere, a link without a collision.
    #[test]
    fn a_collision_the_soil_cannot_read_is_refused() {
        let shank = "<box size=\"0.004 0.002 0.1\"/>";
        let r = robot("<box size=\"0.01 0.0125 0.003\"/>", "0 0.1 0", shank);
        let err = read("t", &r, "f", "s").unwrap_err().to_string();
        assert!(err.contains("link 'f' has a rotated <collision>"), "{err}");
        let r = robot("<sphere radius=\"0.005\"/>", "0 0 0", shank);
        let err = read("t", &r, "f", "s").unwrap_err().to_string();
        assert!(err.contains("link 'f' has a <collision> Sphere"), "{err}");
        let r = robot(
            "<box size=\"0.01 0.0125 0.003\"/>",
            "0 0 0",
            "<sphere radius=\"0.005\"/>",
        );
        let err = read("t", &r, "f", "s").unwrap_err().to_string();
        assert!(err.contains("link 's' has a <collision> Sphere"), "{err}");
        let err = read("t", &r, "f", "missing").unwrap_err().to_string();
        assert!(err.contains("link 'missing' has no <collision>"), "{err}");
    }
}
