//! The recorded messages: one Rust struct per ROS 2 message type.
//!
//! Each struct is declared once, with `ros_msg!`, as its fields in wire order with the ROS type
//! of each; the `.msg` schema text, the CDR encoder and the decoder are all generated from that
//! one list, so the run loop that writes a message, `view` and the validation capture that read
//! it cannot disagree about its layout. Well-known types are used where one fits
//! (`tf2_msgs/msg/TFMessage` for `/tf`, `geometry_msgs/msg/WrenchStamped` for the F/T sensor);
//! the rest are `testbed_msgs/msg/*`, whose definitions travel in the schema.
//!
//! Strings borrow: a message being written borrows its names from the model, a decoded one
//! borrows from the payload, so neither allocates per field.

use std::collections::BTreeMap;

use super::cdr::{Cdr, CdrError, CdrReader};
use super::math::{DQuat, DVec3};

/// The world frame's name in the recording: the soil bin.
pub const SOIL_BIN_FRAME: &str = "soil_bin";

/// The recorded topics.
pub mod topic {
    /// Every link's pose ([`super::TfMessage`]).
    pub const TF: &str = "/tf";
    /// The F/T sensor ([`super::WrenchStamped`]).
    pub const FT_SENSOR: &str = "/testbed/ft_sensor";
    /// The leg potentiometer ([`super::Potentiometer`]).
    pub const POTENTIOMETER: &str = "/testbed/leg/potentiometer";
    /// The carriage and its encoder ([`super::Carriage`]).
    pub const CARRIAGE: &str = "/testbed/carriage";
    /// The motion capture ([`super::MocapMarkers`]).
    pub const MOCAP: &str = "/testbed/mocap/markers";
    /// The soil model's state and forces ([`super::SoilContact`]).
    pub const SOIL_CONTACT: &str = "/testbed/soil/contact";
    /// The carriage's load cell ([`super::LoadCell`]).
    pub const LOAD_CELL: &str = "/testbed/carriage/load_cell";
    /// The deformed soil surface ([`super::SoilHeightField`]).
    pub const SOIL_HEIGHT_FIELD: &str = "/testbed/soil/height_field";
    /// The on-line soil estimate, with an `[estimator]` ([`super::SoilEstimate`]).
    pub const ESTIMATE: &str = "/testbed/estimate";
}

/// Names of the motion-capture markers, in the order of a [`MocapMarkers`] message.
pub mod markers {
    /// The marker on the carriage.
    pub const CARRIAGE: &str = "carriage";
    /// The marker on the foot.
    pub const FOOT: &str = "foot";
}

/// A value with a CDR layout (XCDR1, little-endian; see [`super::cdr`]).
pub trait CdrField<'a>: Sized {
    /// Appends the value.
    fn write(&self, w: &mut Cdr);
    /// Reads the value.
    fn read(r: &mut CdrReader<'a>) -> Result<Self, CdrError>;
}

/// A type as it appears in a `ros2msg` schema.
pub trait RosType {
    /// Its full name (`pkg/Type` for a nested type, `pkg/msg/Type` for a topic's type); `None`
    /// for a primitive or a sequence, which need no definition of their own.
    const NAME: Option<&'static str>;
    /// Its `.msg` definition (empty for a primitive).
    const DEFINITION: &'static str;
    /// Adds the named types it uses, depth first, each once, as (name, definition).
    fn collect(out: &mut Vec<(&'static str, &'static str)>);
}

/// A message recorded on a topic of its own.
pub trait Message<'a>: CdrField<'a> + RosType {
    /// The topic.
    const TOPIC: &'static str;
    /// The named types of its schema, in the order they follow its definition.
    const DEPENDENCIES: &'static [&'static str];
}

macro_rules! primitive {
    ($t:ty, $write:ident, $read:ident) => {
        impl CdrField<'_> for $t {
            #[inline]
            fn write(&self, w: &mut Cdr) {
                w.$write(*self);
            }
            #[inline]
            fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
                r.$read()
            }
        }
        impl RosType for $t {
            const NAME: Option<&'static str> = None;
            const DEFINITION: &'static str = "";
            fn collect(_: &mut Vec<(&'static str, &'static str)>) {}
        }
    };
}
primitive!(f64, f64, f64);
primitive!(i32, i32, i32);
primitive!(u32, u32, u32);
primitive!(bool, bool, bool);

impl<'a> CdrField<'a> for &'a str {
    #[inline]
    fn write(&self, w: &mut Cdr) {
        w.string(self);
    }
    #[inline]
    fn read(r: &mut CdrReader<'a>) -> Result<Self, CdrError> {
        r.str()
    }
}
impl RosType for &str {
    const NAME: Option<&'static str> = None;
    const DEFINITION: &'static str = "";
    fn collect(_: &mut Vec<(&'static str, &'static str)>) {}
}

/// `geometry_msgs/Vector3` (and `Point`): x, y, z.
impl CdrField<'_> for DVec3 {
    #[inline]
    fn write(&self, w: &mut Cdr) {
        w.f64(self.x).f64(self.y).f64(self.z);
    }
    #[inline]
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(DVec3::new(r.f64()?, r.f64()?, r.f64()?))
    }
}
impl RosType for DVec3 {
    const NAME: Option<&'static str> = Some("geometry_msgs/Vector3");
    const DEFINITION: &'static str = "float64 x\nfloat64 y\nfloat64 z\n";
    fn collect(out: &mut Vec<(&'static str, &'static str)>) {
        add_named::<Self>(out);
    }
}

/// `geometry_msgs/Quaternion`: x, y, z, w.
impl CdrField<'_> for DQuat {
    #[inline]
    fn write(&self, w: &mut Cdr) {
        w.f64(self.x).f64(self.y).f64(self.z).f64(self.w);
    }
    #[inline]
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(DQuat::from_xyzw(r.f64()?, r.f64()?, r.f64()?, r.f64()?))
    }
}
impl RosType for DQuat {
    const NAME: Option<&'static str> = Some("geometry_msgs/Quaternion");
    const DEFINITION: &'static str = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
    fn collect(out: &mut Vec<(&'static str, &'static str)>) {
        add_named::<Self>(out);
    }
}

/// An unbounded sequence: a u32 count, then the elements.
impl<'a, T: CdrField<'a>> CdrField<'a> for Vec<T> {
    fn write(&self, w: &mut Cdr) {
        w.sequence(self.len());
        for x in self {
            x.write(w);
        }
    }
    fn read(r: &mut CdrReader<'a>) -> Result<Self, CdrError> {
        let n = r.u32()? as usize;
        // A corrupt count must not reserve gigabytes: every element takes at least one byte.
        let mut v = Vec::with_capacity(n.min(r.remaining()));
        for _ in 0..n {
            v.push(T::read(r)?);
        }
        Ok(v)
    }
}
impl<T: RosType> RosType for Vec<T> {
    const NAME: Option<&'static str> = None;
    const DEFINITION: &'static str = "";
    fn collect(out: &mut Vec<(&'static str, &'static str)>) {
        T::collect(out);
    }
}

/// Adds `T` itself (if named and not yet there); its fields' types come after it.
fn add_named<T: RosType>(out: &mut Vec<(&'static str, &'static str)>) -> bool {
    match T::NAME {
        Some(name) if !out.iter().any(|(n, _)| *n == name) => {
            out.push((name, T::DEFINITION));
            true
        }
        _ => false,
    }
}

/// Declares a message struct from its fields in wire order, each `name: RustType = "ros type"`,
/// and generates its `.msg` definition (an optional leading comment, then one line per field),
/// its encoder and its decoder. A struct that borrows strings is written `Name<'a>`.
macro_rules! ros_msg {
    ($(#[$d:meta])* $name:ident<'a> = $($rest:tt)*) => {
        ros_msg!(@go [$(#[$d])*] $name [<'a>] $($rest)*);
    };
    ($(#[$d:meta])* $name:ident = $($rest:tt)*) => {
        ros_msg!(@go [$(#[$d])*] $name [] $($rest)*);
    };
    (@go [$($d:tt)*] $name:ident [$($g:tt)*] $ros:literal, $comment:literal {
        $($(#[$fd:meta])* $f:ident : $ty:ty = $rf:literal,)*
    }) => {
        $($d)*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name $($g)* {
            $($(#[$fd])* pub $f: $ty,)*
        }
        impl<'a> CdrField<'a> for $name $($g)* {
            #[inline]
            fn write(&self, w: &mut Cdr) {
                $(self.$f.write(w);)*
            }
            #[inline]
            fn read(r: &mut CdrReader<'a>) -> Result<Self, CdrError> {
                Ok($name { $($f: CdrField::read(r)?,)* })
            }
        }
        impl $($g)* RosType for $name $($g)* {
            const NAME: Option<&'static str> = Some($ros);
            const DEFINITION: &'static str = concat!($comment, $($rf, " ", stringify!($f), "\n",)*);
            fn collect(out: &mut Vec<(&'static str, &'static str)>) {
                if add_named::<Self>(out) {
                    $(<$ty as RosType>::collect(out);)*
                }
            }
        }
    };
}

ros_msg! {
    /// `builtin_interfaces/Time`.
    Time = "builtin_interfaces/Time", "" {
        /// Whole seconds.
        sec: i32 = "int32",
        /// Nanoseconds past `sec`.
        nanosec: u32 = "uint32",
    }
}

impl Time {
    /// `t` [s] to the nearest nanosecond.
    pub fn from_secs(t: f64) -> Time {
        let ns = (t * 1e9).round() as u64;
        Time {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// The time in seconds.
    pub fn secs(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

ros_msg! {
    /// `std_msgs/Header`: the time of the reading and the frame it is in.
    Header<'a> = "std_msgs/Header", "" {
        /// Simulated time of the reading.
        stamp: Time = "builtin_interfaces/Time",
        /// The frame of its vectors.
        frame_id: &'a str = "string",
    }
}

impl<'a> Header<'a> {
    /// A header at simulated time `t` [s] in `frame_id`.
    pub fn new(t: f64, frame_id: &'a str) -> Header<'a> {
        Header {
            stamp: Time::from_secs(t),
            frame_id,
        }
    }
}

ros_msg! {
    /// `geometry_msgs/Transform`.
    Transform = "geometry_msgs/Transform", "" {
        /// Origin [m].
        translation: DVec3 = "Vector3",
        /// Unit quaternion (x, y, z, w).
        rotation: DQuat = "Quaternion",
    }
}

ros_msg! {
    /// `geometry_msgs/TransformStamped`: one link's pose in the header's frame.
    TransformStamped<'a> = "geometry_msgs/TransformStamped", "" {
        /// Time and parent frame.
        header: Header<'a> = "std_msgs/Header",
        /// The link.
        child_frame_id: &'a str = "string",
        /// The link's pose.
        transform: Transform = "Transform",
    }
}

ros_msg! {
    /// `/tf`: every link's pose in the soil-bin frame (ground truth).
    TfMessage<'a> = "tf2_msgs/msg/TFMessage", "" {
        /// One per link.
        transforms: Vec<TransformStamped<'a>> = "geometry_msgs/TransformStamped[]",
    }
}

ros_msg! {
    /// `geometry_msgs/Wrench`.
    Wrench = "geometry_msgs/Wrench", "" {
        /// Force [N].
        force: DVec3 = "Vector3",
        /// Torque [N·m].
        torque: DVec3 = "Vector3",
    }
}

ros_msg! {
    /// `/testbed/ft_sensor`: what the foot exerts on the F/T sensor, in the sensor's frame.
    WrenchStamped<'a> = "geometry_msgs/msg/WrenchStamped", "" {
        /// Time and the sensor frame.
        header: Header<'a> = "std_msgs/Header",
        /// The reading, with noise and bias.
        wrench: Wrench = "Wrench",
    }
}

ros_msg! {
    /// `/testbed/leg/potentiometer`.
    Potentiometer<'a> = "testbed_msgs/msg/Potentiometer",
        "# Leg potentiometer: spring compression and the load it stands for (preload + k x compression).\n" {
        /// Time and the lower leg's frame.
        header: Header<'a> = "std_msgs/Header",
        /// Spring compression, with noise [m].
        compression_m: f64 = "float64",
        /// preload + k × compression [N].
        load_n: f64 = "float64",
        /// The servo's load set-point [N] (NaN without one).
        setpoint_n: f64 = "float64",
    }
}

ros_msg! {
    /// `/testbed/carriage`.
    Carriage<'a> = "testbed_msgs/msg/Carriage",
        "# Carriage on the linear bearings: mode (free, driven, braked), true state and encoder.\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// `free`, `driven` or `braked`.
        mode: &'a str = "string",
        /// Position along the rails [m] (ground truth).
        position_m: f64 = "float64",
        /// Velocity along the rails [m/s] (ground truth).
        velocity_m_s: f64 = "float64",
        /// The encoder's quantised position [m].
        encoder_position_m: f64 = "float64",
    }
}

ros_msg! {
    /// `/testbed/carriage/load_cell`: the force the brake or drive puts on the carriage along
    /// the rails (what a single-leg rig's load cell reads as drawbar pull), and the bearings'
    /// friction apart.
    LoadCell<'a> = "testbed_msgs/msg/LoadCell",
        "# Carriage load cell: the brake's or drive's force on the carriage along the rails (+x, N, with noise), and the bearings' friction (ground truth, N).\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// The brake's or drive's force on the carriage, as the load cell reads it [N].
        tow_force_n: f64 = "float64",
        /// The bearings' friction on the carriage (not seen by the load cell) [N].
        bearing_friction_n: f64 = "float64",
    }
}

ros_msg! {
    /// One motion-capture marker.
    MocapMarker<'a> = "testbed_msgs/MocapMarker", "" {
        /// Its name ([`markers`]).
        name: &'a str = "string",
        /// Below the soil surface, so not seen; the position is then NaN.
        occluded: bool = "bool",
        /// Measured position in the bin frame [m].
        position_m: DVec3 = "geometry_msgs/Vector3",
    }
}

ros_msg! {
    /// `/testbed/mocap/markers`.
    MocapMarkers<'a> = "testbed_msgs/msg/MocapMarkers",
        "# Motion-capture markers in the soil-bin frame; an occluded marker (below the soil) has no position.\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// Every marker, visible or not.
        markers: Vec<MocapMarker<'a>> = "testbed_msgs/MocapMarker[]",
    }
}

ros_msg! {
    /// `/testbed/soil/contact`: the soil model's state and forces (ground truth).
    SoilContact<'a> = "testbed_msgs/msg/SoilContact",
        "# Ground-truth foot-soil state and the soil's forces on the foot (components along the rails, signed, N).\n" {
        /// Time and the foot's frame.
        header: Header<'a> = "std_msgs/Header",
        /// Sinkage of the foot base [m].
        sinkage_m: f64 = "float64",
        /// Deepest plastic sinkage under the foot [m].
        plastic_sinkage_m: f64 = "float64",
        /// Slip ratio 1 - V/Vt from the foot's and the carriage's velocities (diagnostic; the soil is not told it).
        slip: f64 = "float64",
        /// The foot's slip displacement along the rails during this stance [m].
        shear_displacement_m: f64 = "float64",
        /// Normal force [N].
        normal_n: f64 = "float64",
        /// Horizontal force along the rails [N] (Ho + Fd + Fa + Ff).
        horizontal_n: f64 = "float64",
        /// Shear thrust Ho: the nodes' shear [N].
        shear_ho_n: f64 = "float64",
        /// Draught Fd, mobilised [N].
        draught_fd_n: f64 = "float64",
        /// Active force Fa, mobilised [N].
        active_fa_n: f64 = "float64",
        /// Side friction Ff, mobilised [N].
        friction_ff_n: f64 = "float64",
        /// Rake angle of the face the soil acts on [rad].
        rake_rad: f64 = "float64",
        /// Depth of the leading face below the surface ahead of it [m].
        face_depth_m: f64 = "float64",
        /// Centre of pressure of the normal node forces along the rails, bin frame [m].
        pressure_centre_x_m: f64 = "float64",
        /// Sole area in contact [m^2].
        contact_area_m2: f64 = "float64",
        /// Moment of the soil on the foot about the foot base centre, about the bin's Y [N m].
        moment_y_n_m: f64 = "float64",
        /// The soil's elastic store [J].
        elastic_energy_j: f64 = "float64",
        /// Work of the soil on the foot since the start [J].
        work_j: f64 = "float64",
        /// Energy dissipated by the soil since the start [J].
        dissipation_j: f64 = "float64",
        /// The explicit coupling's bound on energy created, summed since the start [J].
        slack_j: f64 = "float64",
        /// The sole's own vertical force: its nodes', without the face's and the damper's [N].
        sole_normal_n: f64 = "float64",
        /// The foot base centre as the soil took it, at the step's start, bin frame [m].
        sole_position_m: DVec3 = "geometry_msgs/Vector3",
        /// The foot's orientation as the soil took it, at the step's start.
        sole_orientation: DQuat = "geometry_msgs/Quaternion",
    }
}

ros_msg! {
    /// `/testbed/soil/height_field`: the soil surface where the foot has left it, the
    /// footprints (ground truth).
    SoilHeightField<'a> = "testbed_msgs/msg/SoilHeightField",
        "# The deformed soil surface in the bin frame (m): one point per grid node with plastic sinkage, z = minus that sinkage; untouched soil is at z = 0.\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// The grid's node spacing [m].
        node_spacing_m: f64 = "float64",
        /// The nodes below the undisturbed surface: (x, y, surface height) [m].
        nodes_m: Vec<DVec3> = "geometry_msgs/Vector3[]",
    }
}

ros_msg! {
    /// `/testbed/estimate`: the on-line soil estimate, from the sensors only, and the live
    /// GO/NO-GO of a vehicle on a slope at it.
    SoilEstimate<'a> = "testbed_msgs/msg/SoilEstimate",
        "# On-line soil estimate (EKF over k_eq = kc/b + kphi, n and tau_max at sigma_ref, from the sensors only, with the soil's rate coefficient known) and the live GO/NO-GO of a vehicle on a slope.\n" {
        /// Time and the bin frame.
        header: Header<'a> = "std_msgs/Header",
        /// The parameters (k_eq, n, tau_max_pa).
        names: Vec<&'a str> = "string[]",
        /// Their values (N/m^(n+2), -, Pa).
        values: Vec<f64> = "float64[]",
        /// Their 1-sigma.
        sigmas: Vec<f64> = "float64[]",
        /// Whether the data identify each (estimated, 95 % interval narrower than the value, sigma at most half the prior's, no lack of fit).
        identified: Vec<bool> = "bool[]",
        /// The sum over the updates so far of innovation^2 / its predicted variance (chi-square with one degree of freedom per update when the filter's model describes the data).
        innovation_chi2: f64 = "float64",
        /// The updates summed.
        innovation_count: u32 = "uint32",
        /// Whether that sum exceeds its chi-square 95 % point: the law, its error model or the prior does not describe the data; the parameters are then not identified and the verdict is UNDECIDED.
        lack_of_fit: bool = "bool",
        /// The soil's rate coefficient the settle was read with [Pa s/m] (known, not estimated).
        rate_pa_s_m: f64 = "float64",
        /// The normal stress tau_max is stated at [Pa].
        sigma_ref_pa: f64 = "float64",
        /// The foot's Bekker width b of k_eq [m].
        bekker_b_m: f64 = "float64",
        /// The GO/NO-GO's vehicle.
        vehicle: &'a str = "string",
        /// Its slope [deg].
        slope_deg: f64 = "float64",
        /// GO (the available thrust's 95 % interval above the required), NO-GO (below it) or UNDECIDED.
        verdict: &'a str = "string",
        /// Available thrust at the estimate [N].
        available_n: f64 = "float64",
        /// Its 95 % interval's lower end (delta method) [N].
        available_low_n: f64 = "float64",
        /// Its upper end [N].
        available_high_n: f64 = "float64",
        /// Required thrust [N].
        required_n: f64 = "float64",
    }
}

/// Binds each message type to its topic and lists the topics: `fn NAME` returns them as
/// (topic, ROS type, `ros2msg` schema text), `fn DEPS` (tests) their dependency lists.
macro_rules! topics {
    (fn $list:ident, $deps:ident; $($t:ident = $topic:ident [$($dep:literal),*];)*) => {
        $(impl<'a> Message<'a> for $t<'a> {
            const TOPIC: &'static str = topic::$topic;
            const DEPENDENCIES: &'static [&'static str] = &[$($dep),*];
        })*
        /// Every topic bound here: (topic, ROS type, `ros2msg` schema text).
        pub fn $list() -> Vec<(&'static str, &'static str, String)> {
            vec![$((topic::$topic, <$t as RosType>::NAME.unwrap_or(""), schema_text::<$t>()),)*]
        }
        #[cfg(test)]
        fn $deps() -> Vec<(&'static str, Vec<&'static str>, Vec<&'static str>)> {
            vec![$((topic::$topic, <$t as Message>::DEPENDENCIES.to_vec(), dependencies_found::<$t>()),)*]
        }
    };
}

pub mod rover;

topics! {
    fn topics, dependency_sets;
    TfMessage = TF [
        "geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time",
        "geometry_msgs/Transform", "geometry_msgs/Vector3", "geometry_msgs/Quaternion"
    ];
    WrenchStamped = FT_SENSOR [
        "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Wrench", "geometry_msgs/Vector3"
    ];
    Potentiometer = POTENTIOMETER ["std_msgs/Header", "builtin_interfaces/Time"];
    Carriage = CARRIAGE ["std_msgs/Header", "builtin_interfaces/Time"];
    MocapMarkers = MOCAP [
        "testbed_msgs/MocapMarker", "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Vector3"
    ];
    SoilContact = SOIL_CONTACT [
        "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Vector3", "geometry_msgs/Quaternion"
    ];
    LoadCell = LOAD_CELL ["std_msgs/Header", "builtin_interfaces/Time"];
    SoilHeightField = SOIL_HEIGHT_FIELD [
        "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Vector3"
    ];
    SoilEstimate = ESTIMATE ["std_msgs/Header", "builtin_interfaces/Time"];
}

/// The named types `M` uses, as its fields reach them.
#[cfg(test)]
pub(crate) fn dependencies_found<'a, M: Message<'a>>() -> Vec<&'static str> {
    let mut all = Vec::new();
    M::collect(&mut all);
    all.into_iter().skip(1).map(|(n, _)| n).collect()
}

/// The `ros2msg` schema text of `M`: its definition, then each dependency after a line of
/// 80 `=` and `MSG: pkg/Type` (the layout `ros2 bag` and the Python decoders use).
pub fn schema_text<'a, M: Message<'a>>() -> String {
    let mut all = Vec::new();
    M::collect(&mut all);
    let defs: BTreeMap<&str, &str> = all.into_iter().collect();
    let mut s = M::DEFINITION.to_string();
    for d in M::DEPENDENCIES {
        s.push_str(&"=".repeat(80));
        s.push_str(&format!("\nMSG: {d}\n"));
        s.push_str(defs.get(d).copied().unwrap_or(""));
    }
    s
}

/// Encodes `msg` into `buf` (cleared first) and returns the payload.
pub fn encode<'b, 'a, M: Message<'a>>(msg: &M, buf: &'b mut Cdr) -> &'b [u8] {
    buf.clear();
    msg.write(buf);
    buf.bytes()
}

/// Decodes a payload recorded on `M::TOPIC`.
pub fn decode<'a, M: Message<'a>>(payload: &'a [u8]) -> Result<M, CdrError> {
    M::read(&mut CdrReader::new(payload)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Every explicit dependency list holds exactly the types the fields reach: a nested type
    // added to a message without its definition in the schema fails here.
    #[test]
    fn schemas_list_every_type_their_fields_use() {
        for (topic, listed, found) in dependency_sets() {
            let (mut a, mut b) = (listed.clone(), found.clone());
            a.sort();
            b.sort();
            assert_eq!(a, b, "{topic}: listed {listed:?}, reached {found:?}");
        }
    }

    // The definitions come from the field lists: the SoilContact text, as the ROS tools read it.
    #[test]
    fn soil_contact_definition_is_its_field_list() {
        let s = schema_text::<SoilContact>();
        assert!(s.starts_with("# Ground-truth"));
        assert!(s.contains("\nstd_msgs/Header header\nfloat64 sinkage_m\nfloat64 plastic_sinkage_m\n"));
        assert!(
            s.contains("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"),
            "{s}"
        );
        assert!(s.contains("\ngeometry_msgs/Vector3 sole_position_m\n"), "{s}");
        assert!(
            s.ends_with("MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"),
            "{s}"
        );
    }

    // Encoding then decoding gives the message back, for every topic's type.
    #[test]
    fn messages_round_trip() {
        let h = Header::new(1.234_567_891, "foot");
        let tf = TfMessage {
            transforms: vec![TransformStamped {
                header: h.clone(),
                child_frame_id: "hip_link",
                transform: Transform {
                    translation: DVec3::new(1.0, -2.0, 3.5),
                    rotation: DQuat::from_xyzw(0.0, 0.6, 0.0, 0.8),
                },
            }],
        };
        let mut buf = Cdr::new();
        let bytes = encode(&tf, &mut buf).to_vec();
        assert_eq!(decode::<TfMessage>(&bytes).unwrap(), tf);
        let mocap = MocapMarkers {
            header: h.clone(),
            markers: vec![MocapMarker {
                name: markers::FOOT,
                occluded: true,
                position_m: DVec3::new(0.1, 0.2, 0.3),
            }],
        };
        let bytes = encode(&mocap, &mut buf).to_vec();
        assert_eq!(decode::<MocapMarkers>(&bytes).unwrap(), mocap);
        let pot = Potentiometer {
            header: h,
            compression_m: 1e-3,
            load_n: 0.5,
            setpoint_n: 0.63,
        };
        let bytes = encode(&pot, &mut buf).to_vec();
        assert_eq!(decode::<Potentiometer>(&bytes).unwrap(), pot);
        // A payload cut short is an error, not a panic or a default.
        assert!(decode::<Potentiometer>(&bytes[..bytes.len() - 1]).is_err());
    }

    // .ci/check_recording.py reads recordings without project code, so it keeps its own list
    // of topics and types: a consistency check that the list is this module's.
    #[test]
    fn the_python_recording_check_expects_these_topics() {
        let py = include_str!("../../../.ci/check_recording.py");
        let block = |name: &str| {
            let b = &py[py.find(name).unwrap()..];
            b[..b.find('}').unwrap()].to_string()
        };
        let (always, optional) = (block("EXPECTED = {"), block("OPTIONAL = {"));
        for (topic, ty, _) in topics() {
            let line = format!("\"{topic}\": \"{ty}\",");
            assert!(always.contains(&line) || optional.contains(&line), "{topic} {ty}");
        }
        assert_eq!(
            always.matches(": \"").count() + optional.matches(": \"").count(),
            topics().len()
        );
    }

    // The header's time survives the nanosecond rounding; 1.5 s is 1 s + 5e8 ns.
    #[test]
    fn time_is_seconds_and_nanoseconds() {
        let t = Time::from_secs(1.5);
        assert_eq!((t.sec, t.nanosec), (1, 500_000_000));
        assert!((Time::from_secs(2.000_000_001).secs() - 2.000_000_001).abs() < 1e-12);
    }
}
