//! The walking rover's recorded messages (`testbed-sim rover run`), declared as the testbed's
//! are. Its recording also carries `/tf` (every URDF link, [`super::TfMessage`]) and the
//! footprints on [`topic::HEIGHT_FIELD`] ([`super::SoilHeightField`]).

#[cfg(test)]
use super::dependencies_found;
use super::{CdrField, Header, Message, RosType, SoilHeightField, TfMessage, add_named, schema_text};
use crate::sim::cdr::{Cdr, CdrError, CdrReader};
use crate::sim::math::DVec3;

/// The rover's topics.
pub mod topic {
    /// The joints' angles and rates ([`super::JointState`]).
    pub const JOINT_STATES: &str = "/rover/joint_states";
    /// Every foot: plan, contact, soil force ([`super::RoverFeet`]).
    pub const FEET: &str = "/rover/feet";
    /// The tether's load cell ([`super::TetherLoadCell`]).
    pub const TETHER: &str = "/rover/tether/load_cell";
    /// The body, the gait and the stability margin ([`super::RoverStatus`]).
    pub const STATUS: &str = "/rover/status";
    /// The footprints of every foot ([`super::SoilHeightField`]).
    pub const HEIGHT_FIELD: &str = "/rover/soil/height_field";
}

ros_msg! {
    /// `/rover/joint_states`: each joint's angle and rate, as the servos read them.
    JointState<'a> = "sensor_msgs/msg/JointState",
        "# The rover's joints (coxa, femur, tibia of each leg): angle (rad) and rate (rad/s). effort is empty: rapier writes back no impulse of a multibody's internal motors, so no joint torque is measured.\n" {
        /// Time (the frame is empty: joints have none).
        header: Header<'a> = "std_msgs/Header",
        /// Joint names, as in the rover's URDF.
        name: Vec<&'a str> = "string[]",
        /// Angles [rad].
        position: Vec<f64> = "float64[]",
        /// Rates [rad/s].
        velocity: Vec<f64> = "float64[]",
        /// Empty (not measured, see the comment).
        effort: Vec<f64> = "float64[]",
    }
}

ros_msg! {
    /// One foot.
    RoverFoot<'a> = "testbed_msgs/RoverFoot", "" {
        /// The foot link's name.
        name: &'a str = "string",
        /// In stance by the gait's plan.
        planned_stance: bool = "bool",
        /// Carried by the floor (its normal load above 2 % of an equal share).
        loaded: bool = "bool",
        /// The sole's centre, bin frame [m].
        position_m: DVec3 = "geometry_msgs/Vector3",
        /// Its velocity, bin frame [m/s].
        velocity_m_s: DVec3 = "geometry_msgs/Vector3",
        /// The floor's force on the foot, bin frame [N] (on the rigid floor its normal part only).
        force_n: DVec3 = "geometry_msgs/Vector3",
        /// Sinkage of the sole's centre below the undisturbed surface [m].
        sinkage_m: f64 = "float64",
        /// The sole's shear thrust Ho along X [N].
        shear_ho_n: f64 = "float64",
        /// The face's draught Fd, mobilised [N].
        draught_fd_n: f64 = "float64",
        /// The active force Fa, mobilised [N].
        active_fa_n: f64 = "float64",
        /// The side friction Ff, mobilised [N].
        friction_ff_n: f64 = "float64",
        /// Rake of the face the soil acts on [rad].
        rake_rad: f64 = "float64",
        /// Depth of the leading face below the surface ahead of it [m].
        face_depth_m: f64 = "float64",
        /// A loaded stance foot's slip, minus its speed along X over the commanded body speed
        /// (0 planted, 1 sliding back at the stance's speed); NaN otherwise or standing.
        stance_slip: f64 = "float64",
    }
}

ros_msg! {
    /// `/rover/feet`.
    RoverFeet<'a> = "testbed_msgs/msg/RoverFeet",
        "# Every foot of the rover, leg order (left then right, front to back): the gait's plan, the floor's force and the soil's terms; equal_share_n is the weight over every foot, m g cos(theta) / n (LPTPT's stance leg carries m g cos(theta) / n_stance).\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// m g cos θ / n [N].
        equal_share_n: f64 = "float64",
        /// Leg order.
        feet: Vec<RoverFoot<'a>> = "testbed_msgs/RoverFoot[]",
    }
}

ros_msg! {
    /// `/rover/tether/load_cell`.
    TetherLoadCell<'a> = "testbed_msgs/msg/TetherLoadCell",
        "# The tether pulling the body backwards along -x of the bin, as its load cell reads it (N), and over the weight m g cos(theta).\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// The pull [N].
        pull_n: f64 = "float64",
        /// Over the weight.
        fraction_of_weight: f64 = "float64",
    }
}

ros_msg! {
    /// `/rover/status`.
    RoverStatus<'a> = "testbed_msgs/msg/RoverStatus",
        "# The rover's body and gait: phase in cycles, feet planned in stance and loaded, the static stability margin of the loaded feet (m, negative: the centre of mass outside their polygon), body contact with the floor, slip 1 - v/v* (NaN standing), attitude (rad), and counts over the run.\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// `wave`, `ripple`, `tripod` or `crawl`.
        gait: &'a str = "string",
        /// The gait's phase [cycles] (0 standing).
        phase: f64 = "float64",
        /// Feet in stance by the plan.
        planned_stance: u32 = "uint32",
        /// Feet the floor carries.
        loaded_feet: u32 = "uint32",
        /// Static stability margin [m].
        stability_margin_m: f64 = "float64",
        /// The body box reaches the floor.
        body_touches: bool = "bool",
        /// The body's velocity, bin frame [m/s].
        body_velocity_m_s: DVec3 = "geometry_msgs/Vector3",
        /// 1 − v_x / v* (NaN while standing).
        slip: f64 = "float64",
        /// The hips' height above the undisturbed surface [m].
        body_height_m: f64 = "float64",
        /// Yaw [rad].
        yaw_rad: f64 = "float64",
        /// Pitch [rad].
        pitch_rad: f64 = "float64",
        /// Roll [rad].
        roll_rad: f64 = "float64",
        /// Joint-steps whose servo torque reached its limit, since the start.
        saturated_joint_steps: u32 = "uint32",
        /// Joint targets clamped to a limit, since the start.
        clamped_targets: u32 = "uint32",
        /// Foot targets out of reach, since the start.
        unreachable_targets: u32 = "uint32",
    }
}

topics! {
    fn message_topics, dependency_sets;
    JointState = JOINT_STATES ["std_msgs/Header", "builtin_interfaces/Time"];
    RoverFeet = FEET [
        "testbed_msgs/RoverFoot", "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Vector3"
    ];
    TetherLoadCell = TETHER ["std_msgs/Header", "builtin_interfaces/Time"];
    RoverStatus = STATUS ["std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Vector3"];
}

/// Every topic of a rover recording: (topic, ROS type, `ros2msg` schema text).
pub fn topics() -> Vec<(&'static str, &'static str, String)> {
    let shared = [
        (super::topic::TF, TfMessage::NAME, schema_text::<TfMessage>()),
        (
            topic::HEIGHT_FIELD,
            SoilHeightField::NAME,
            schema_text::<SoilHeightField>(),
        ),
    ];
    let shared = shared.into_iter().map(|(t, n, s)| (t, n.unwrap_or(""), s));
    shared.chain(message_topics()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::msgs::{decode, encode};

    // Every explicit dependency list holds exactly the types the fields reach.
    #[test]
    fn schemas_list_every_type_their_fields_use() {
        for (topic, listed, found) in dependency_sets() {
            let (mut a, mut b) = (listed.clone(), found.clone());
            a.sort();
            b.sort();
            assert_eq!(a, b, "{topic}: listed {listed:?}, reached {found:?}");
        }
    }

    // Encoding then decoding gives the message back; a payload cut short is an error.
    #[test]
    fn messages_round_trip() {
        let mut buf = Cdr::new();
        let feet = RoverFeet {
            header: Header::new(0.25, "soil_bin"),
            equal_share_n: 0.53,
            feet: vec![RoverFoot {
                name: "l1_foot",
                planned_stance: true,
                loaded: false,
                position_m: DVec3::new(0.1, 0.05, -0.01),
                velocity_m_s: DVec3::new(-1e-3, 0.0, 0.0),
                force_n: DVec3::new(0.1, 0.0, 0.5),
                sinkage_m: 0.01,
                shear_ho_n: 0.05,
                draught_fd_n: 0.02,
                active_fa_n: -0.01,
                friction_ff_n: 0.01,
                rake_rad: 1.5,
                face_depth_m: 0.008,
                stance_slip: f64::NAN,
            }],
        };
        let bytes = encode(&feet, &mut buf).to_vec();
        let back = decode::<RoverFeet>(&bytes).unwrap();
        assert!(back.feet[0].stance_slip.is_nan());
        assert_eq!(back.feet[0].name, "l1_foot");
        assert_eq!(back.feet[0].position_m, feet.feet[0].position_m);
        let joints = JointState {
            header: Header::new(1.0, ""),
            name: vec!["l1_coxa", "l1_femur"],
            position: vec![0.1, -0.2],
            velocity: vec![0.0, 1.0],
            effort: vec![],
        };
        let bytes = encode(&joints, &mut buf).to_vec();
        assert_eq!(decode::<JointState>(&bytes).unwrap(), joints);
        assert!(decode::<JointState>(&bytes[..bytes.len() - 1]).is_err());
    }

    // .ci/check_rover_recording.py reads rover recordings without project code, so it keeps
    // its own list of topics and types: a consistency check that the list is this module's.
    #[test]
    fn the_python_rover_check_expects_these_topics() {
        let py = include_str!("../../../../.ci/check_rover_recording.py");
        let block = &py[py.find("EXPECTED = {").unwrap()..];
        let block = &block[..block.find('}').unwrap()];
        for (topic, ty, _) in topics() {
            assert!(block.contains(&format!("\"{topic}\": \"{ty}\",")), "{topic} {ty}");
        }
        assert_eq!(block.matches(": \"").count(), topics().len());
    }

    // The rover's recording lists /tf and the height field beside its own topics, each once.
    #[test]
    fn a_rover_recording_lists_each_topic_once() {
        let t = topics();
        let names: Vec<_> = t.iter().map(|(n, _, _)| *n).collect();
        assert_eq!(
            names,
            [
                "/tf",
                "/rover/soil/height_field",
                "/rover/joint_states",
                "/rover/feet",
                "/rover/tether/load_cell",
                "/rover/status"
            ]
        );
        assert_eq!(t[1].1, "testbed_msgs/msg/SoilHeightField");
        assert!(
            t[3].2.contains("MSG: testbed_msgs/RoverFoot\nstring name\n"),
            "{}",
            t[3].2
        );
    }
}
