//! The rover as a URDF: `base_link` (the body box), and per leg a coxa (revolute about Z at
//! the hip), a femur and a tibia (revolute about the leg's Y, with the signs of
//! [`super::forward`]), and the foot fixed at the tibia's end, level and facing forward at
//! the nominal posture (q = 0, 0, 90°: tibia straight down). Every link is a rod along its
//! frame's X with its mass at mid-length, as thick as the vehicle's shank (`leg_width_m`). The
//! body, the foot (the vehicle's box or disc, its sole at the tibia's end) and the tibia (the
//! shank, a square prism `leg_width_m` on a side) carry collision geometry: the soil's elements
//! are sampled from the foot's and the tibia's ([`crate::sim::contact_geometry`]), never from the
//! visuals. The coxa and femur have none (contacts between neighbouring links would need
//! filtering; the rigid floor's colliders are the simulator's own). Limits and efforts are the
//! record's.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write;

use testbed_model::data::VehicleRecord;
use testbed_model::terramech::FootShape;

use super::mounting_yaw;
use crate::sim::math::{DMat3, DQuat, DVec3};

/// The foot pad's thickness as a fraction of its length (the sole is what touches the soil;
/// the pad's thickness only sets its inertia and drawing).
const FOOT_THICKNESS: f64 = 0.25;

/// The foot pad's thickness [m] for `shape` (its sole is the link's origin).
pub fn foot_thickness(shape: &FootShape) -> f64 {
    match *shape {
        FootShape::Rectangle { length, .. } => FOOT_THICKNESS * length,
        FootShape::Circle { radius } => FOOT_THICKNESS * 2.0 * radius,
    }
}

/// The leg names: `l1`, `l2`, … front to back on the left, then `r1`, `r2`, …
pub fn leg_name(legs: usize, i: usize) -> String {
    let per_side = legs / 2;
    if i < per_side {
        format!("l{}", i + 1)
    } else {
        format!("r{}", i - per_side + 1)
    }
}

/// The URDF of `record`'s rover; an error naming the missing section when it has none.
pub fn rover_urdf(record: &VehicleRecord) -> anyhow::Result<String> {
    let Some(rover) = &record.rover else {
        anyhow::bail!(
            "vehicle '{}' has no [vehicle.rover] (body, hips, links, limits): the rover commands need it",
            record.id
        );
    };
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        // XML comments may not hold "--": the command is spelled without its flag.
        "<!-- {} ({}), written by testbed-sim rover urdf from the vehicle database. -->",
        comment_safe(&record.name),
        comment_safe(&record.id)
    );
    let _ = writeln!(s, "<robot name=\"{}\">", attribute_safe(&record.id));
    let [l, w, h] = rover.body_size;
    let box_inertia = |m: f64, [a, b, c]: [f64; 3]| {
        [
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ]
    };
    link(
        &mut s,
        "base_link",
        rover.body_mass,
        DVec3::ZERO,
        box_inertia(rover.body_mass, [l, w, h]),
        &format!("<box size=\"{l} {w} {h}\"/>"),
        DVec3::ZERO,
        Shape::Solid,
    );
    for i in 0..rover.legs() {
        leg(
            &mut s,
            rover,
            &record.vehicle.leg.foot,
            record.vehicle.leg.leg_width,
            i,
        );
    }
    let _ = writeln!(s, "</robot>");
    Ok(s)
}

/// Leg `i`: coxa, femur and tibia, each a revolute joint and a rod, then the foot.
fn leg(s: &mut String, rover: &testbed_model::data::Rover, shape: &FootShape, shank: f64, i: usize) {
    let names = ["coxa", "femur", "tibia"];
    let leg = leg_name(rover.legs(), i);
    let [hx, hy] = rover.hips[i];
    let mut parent = "base_link".to_string();
    for (k, name) in names.iter().enumerate() {
        let (len, m) = (rover.links[k].length, rover.links[k].mass);
        let child = format!("{leg}_{name}");
        let (origin, rpy, axis) = match k {
            0 => (
                DVec3::new(hx, hy, 0.0),
                [0.0, 0.0, mounting_yaw(rover, i)],
                "0 0 1",
            ),
            1 => (DVec3::new(rover.links[0].length, 0.0, 0.0), [0.0; 3], "0 -1 0"),
            _ => (DVec3::new(rover.links[1].length, 0.0, 0.0), [0.0; 3], "0 1 0"),
        };
        let j = rover.joints[k];
        joint(
            s,
            &child,
            "revolute",
            &parent,
            &child,
            origin,
            rpy,
            Some((axis, j.lower, j.upper, j.torque)),
        );
        let r = 0.5 * shank;
        let across = m * (3.0 * r * r + len * len) / 12.0;
        link(
            s,
            &child,
            m,
            DVec3::new(0.5 * len, 0.0, 0.0),
            [0.5 * m * r * r, across, across],
            &format!("<cylinder radius=\"{r}\" length=\"{len}\"/>"),
            DVec3::new(0.5 * len, 0.0, 0.0),
            if k == 2 {
                Shape::Shank {
                    width: shank,
                    length: len,
                }
            } else {
                Shape::Rod
            },
        );
        parent = child;
    }
    foot(s, &leg, &parent, rover, shape, i);
}

/// The foot link and its fixed joint: the joint's rotation undoes the tibia frame's at the
/// nominal posture, so the foot is level and faces forward there.
fn foot(
    s: &mut String,
    leg: &str,
    parent: &str,
    rover: &testbed_model::data::Rover,
    shape: &FootShape,
    i: usize,
) {
    let tibia = DQuat::from_rotation_z(mounting_yaw(rover, i)) * DQuat::from_rotation_y(FRAC_PI_2);
    let rpy = rpy(tibia.inverse());
    let name = format!("{leg}_foot");
    joint(
        s,
        &name,
        "fixed",
        parent,
        &name,
        DVec3::new(rover.links[2].length, 0.0, 0.0),
        rpy,
        None,
    );
    let m = rover.foot_mass;
    let (geometry, size) = match *shape {
        FootShape::Rectangle { length, width } => {
            let t = foot_thickness(shape);
            (
                format!("<box size=\"{length} {width} {t}\"/>"),
                [length, width, t],
            )
        }
        FootShape::Circle { radius } => {
            let t = foot_thickness(shape);
            (
                format!("<cylinder radius=\"{radius}\" length=\"{t}\"/>"),
                [2.0 * radius, 2.0 * radius, t],
            )
        }
    };
    let [a, b, c] = size;
    let inertia = match *shape {
        FootShape::Rectangle { .. } => [
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ],
        FootShape::Circle { radius } => {
            let side = m * (3.0 * radius * radius + c * c) / 12.0;
            [side, side, 0.5 * m * radius * radius]
        }
    };
    let centre = DVec3::new(0.0, 0.0, 0.5 * c);
    link(s, &name, m, centre, inertia, &geometry, centre, Shape::Solid);
}

/// `text` with no "--" (XML comments may not hold it) and no comment end.
fn comment_safe(text: &str) -> String {
    let mut t = text.replace('>', " ");
    while t.contains("--") {
        t = t.replace("--", "-");
    }
    t
}

/// `text` escaped for an XML attribute.
fn attribute_safe(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// URDF's fixed-axis roll, pitch, yaw of `q` (q = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn rpy(q: DQuat) -> [f64; 3] {
    let m = DMat3::from_quat(q);
    let pitch = (-m.x_axis.z).clamp(-1.0, 1.0).asin();
    [m.y_axis.z.atan2(m.z_axis.z), pitch, m.x_axis.y.atan2(m.x_axis.x)]
}

/// How a link's geometry is drawn and what of it collides.
#[derive(Clone, Copy)]
enum Shape {
    /// Drawn and colliding as given, unrotated (the body, a foot).
    Solid,
    /// A rod along the link's X (URDF's cylinders lie along Z), drawn only.
    Rod,
    /// The tibia: a rod drawn, and colliding as a square prism `width` [m] on a side along X over
    /// its `length` [m], the shank whose width across travel the soil reads
    /// ([`crate::sim::contact_geometry`]; along travel taken equal, as the testbed's: no soil
    /// force depends on it).
    Shank { width: f64, length: f64 },
}

/// A link with its inertial (diagonal, at `com`) and one visual geometry at `at`, and its
/// collision as `shape` says.
#[allow(clippy::too_many_arguments)]
fn link(
    s: &mut String,
    name: &str,
    mass: f64,
    com: DVec3,
    inertia: [f64; 3],
    geometry: &str,
    at: DVec3,
    shape: Shape,
) {
    let rpy = if matches!(shape, Shape::Solid) {
        "0 0 0".to_string()
    } else {
        format!("0 {FRAC_PI_2} 0")
    };
    let [ixx, iyy, izz] = inertia;
    let _ = writeln!(s, "  <link name=\"{name}\">");
    let _ = writeln!(
        s,
        "    <inertial><origin xyz=\"{} {} {}\"/><mass value=\"{mass}\"/><inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{izz}\"/></inertial>",
        com.x, com.y, com.z
    );
    let element = |s: &mut String, tag: &str, rpy: &str, geometry: &str| {
        let _ = writeln!(
            s,
            "    <{tag}><origin xyz=\"{} {} {}\" rpy=\"{rpy}\"/><geometry>{geometry}</geometry></{tag}>",
            at.x, at.y, at.z
        );
    };
    element(s, "visual", &rpy, geometry);
    match shape {
        Shape::Solid => element(s, "collision", &rpy, geometry),
        Shape::Rod => {}
        Shape::Shank { width, length } => element(
            s,
            "collision",
            "0 0 0",
            &format!("<box size=\"{length} {width} {width}\"/>"),
        ),
    }
    let _ = writeln!(s, "  </link>");
}

/// A joint; `limits` = (axis, lower [rad], upper [rad], effort [N·m]) for a revolute one.
#[allow(clippy::too_many_arguments)]
fn joint(
    s: &mut String,
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    origin: DVec3,
    rpy: [f64; 3],
    limits: Option<(&str, f64, f64, f64)>,
) {
    let _ = writeln!(s, "  <joint name=\"{name}\" type=\"{kind}\">");
    let _ = writeln!(s, "    <parent link=\"{parent}\"/><child link=\"{child}\"/>");
    let _ = writeln!(
        s,
        "    <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
        origin.x, origin.y, origin.z, rpy[0], rpy[1], rpy[2]
    );
    if let Some((axis, lower, upper, effort)) = limits {
        // The velocity limit is not the record's (servos' speeds are not published): URDF
        // needs one; 10 rad/s is above any gait here.
        let _ = writeln!(
            s,
            "    <axis xyz=\"{axis}\"/><limit lower=\"{lower}\" upper=\"{upper}\" effort=\"{effort}\" velocity=\"10\"/>"
        );
    }
    let _ = writeln!(s, "  </joint>");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::rover::forward;
    use testbed_model::data::VehicleDb;

    /// Each link's pose in the body frame at joint angles `q` (every leg alike), by walking
    /// the parsed URDF's joint origins and axes.
    fn poses(robot: &urdf_rs::Robot, q: [f64; 3]) -> std::collections::HashMap<String, (DVec3, DQuat)> {
        let mut pose =
            std::collections::HashMap::from([("base_link".to_string(), (DVec3::ZERO, DQuat::IDENTITY))]);
        while pose.len() < robot.links.len() {
            for j in &robot.joints {
                let Some(&(p, r)) = pose.get(&j.parent.link) else {
                    continue;
                };
                let o = &j.origin;
                let [roll, pitch, yaw] = o.rpy.0;
                let local = DQuat::from_rotation_z(yaw)
                    * DQuat::from_rotation_y(pitch)
                    * DQuat::from_rotation_x(roll);
                let angle = match (&j.joint_type, j.name.rsplit('_').next()) {
                    (urdf_rs::JointType::Revolute, Some("coxa")) => q[0],
                    (urdf_rs::JointType::Revolute, Some("femur")) => q[1],
                    (urdf_rs::JointType::Revolute, Some("tibia")) => q[2],
                    _ => 0.0,
                };
                let axis = DVec3::from_array(j.axis.xyz.0);
                let turn = if angle == 0.0 {
                    DQuat::IDENTITY
                } else {
                    DQuat::from_axis_angle(axis.normalize(), angle)
                };
                let child = (p + r * DVec3::from_array(o.xyz.0), r * local * turn);
                pose.insert(j.child.link.clone(), child);
            }
        }
        pose
    }

    // The URDF and the kinematics agree: walking the parsed file's joints puts every sole where
    // `forward` does, at the nominal posture and at another; the foot is level and faces
    // forward at the nominal posture; the masses sum to the vehicle's. Catches an axis of the
    // wrong sign, a mounting yaw mirrored, an rpy convention swapped.
    #[test]
    fn the_urdf_is_the_kinematics() {
        for id in ["safer-1", "lptpt-hexapod-20kg"] {
            let db = VehicleDb::builtin();
            let record = db.get(id).unwrap();
            let rover = record.rover.as_ref().unwrap();
            let robot = urdf_rs::read_from_string(&rover_urdf(record).unwrap()).unwrap();
            assert_eq!(robot.links.len(), 1 + 4 * rover.legs());
            let mass: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
            assert!((mass - record.vehicle.mass).abs() < 1e-9, "{id}: {mass}");
            for q in [[0.0, 0.0, FRAC_PI_2], [0.3, 0.4, 1.2]] {
                let pose = poses(&robot, q);
                for i in 0..rover.legs() {
                    let (p, r) = pose[&format!("{}_foot", leg_name(rover.legs(), i))];
                    let want = forward(rover, i, q);
                    assert!(
                        (p - want).length() < 1e-9,
                        "{id} leg {i} q {q:?}: {p} against {want}"
                    );
                    if q[0] == 0.0 {
                        assert!((r.w.abs() - 1.0).abs() < 1e-12, "{id} leg {i}: foot {r}");
                    }
                }
            }
        }
    }

    // Names that XML would refuse are made safe: no "--" in the comment, escaped attributes.
    #[test]
    fn names_are_made_xml_safe() {
        assert_eq!(comment_safe("a---b -> c"), "a-b -  c");
        assert_eq!(attribute_safe("a\"<&>"), "a&quot;&lt;&amp;&gt;");
    }

    // rpy is URDF's convention: the rotation rebuilt from it is the one taken apart.
    #[test]
    fn rpy_round_trips() {
        let q = DQuat::from_rotation_z(0.7) * DQuat::from_rotation_y(-0.4) * DQuat::from_rotation_x(1.1);
        let [r, p, y] = rpy(q);
        let back = DQuat::from_rotation_z(y) * DQuat::from_rotation_y(p) * DQuat::from_rotation_x(r);
        assert!((back.dot(q).abs() - 1.0).abs() < 1e-12, "{:?}", (r, p, y));
    }
}
