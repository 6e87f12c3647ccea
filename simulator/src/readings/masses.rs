//! The link masses the closed forms need, from the URDF itself.

use anyhow::Context;

/// Link masses the closed forms need, read from the URDF.
#[derive(Debug, Clone, Copy)]
pub struct Masses {
    /// The foot link (below the F/T sensor) [kg].
    pub foot: f64,
    /// Everything below the leg spring [kg].
    pub lower_leg: f64,
    /// Everything on the rails [kg].
    pub moving: f64,
    /// Bearing friction of the rail [N].
    pub bearing_friction: f64,
}

/// The link masses of `urdf`'s testbed.
pub fn masses(urdf: &str) -> anyhow::Result<Masses> {
    let robot = urdf_rs::read_from_string(urdf).context("reading the URDF")?;
    let mass = |link: &str| {
        robot
            .links
            .iter()
            .find(|l| l.name == link)
            .map(|l| l.inertial.mass.value)
            .unwrap_or(0.0)
    };
    // Links below a joint: its child and, recursively, theirs.
    let below = |joint: &str| -> f64 {
        let mut stack: Vec<String> = robot
            .joints
            .iter()
            .filter(|j| j.name == joint)
            .map(|j| j.child.link.clone())
            .collect();
        let mut total = 0.0;
        while let Some(l) = stack.pop() {
            total += mass(&l);
            stack.extend(
                robot
                    .joints
                    .iter()
                    .filter(|j| j.parent.link == l)
                    .map(|j| j.child.link.clone()),
            );
        }
        total
    };
    let rail = robot.joints.iter().find(|j| j.name == "rail");
    Ok(Masses {
        foot: mass("foot"),
        lower_leg: below("leg_spring"),
        moving: below("rail"),
        bearing_friction: rail.and_then(|j| j.dynamics.as_ref()).map_or(0.0, |d| d.friction),
    })
}
