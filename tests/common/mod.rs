//! Helpers shared by the integration tests that run the binary as a user would.

use std::collections::{BTreeMap, BTreeSet};
use std::process::{Command, Output};

/// Runs `testbed-sim` with `args` and returns its output (exit status, stdout, stderr).
#[allow(dead_code)] // not every test crate that includes this module runs the binary this way
pub fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_testbed-sim"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// A fresh temporary directory, removed when the guard drops, also when the test fails.
#[allow(dead_code)] // not every test crate that includes this module writes files
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("testbed-sim-")
        .tempdir()
        .expect("a temporary directory")
}

/// Entity path → the archetypes logged on it, read back from an .rrd with Rerun's decoder.
#[allow(dead_code)] // only the crates that convert recordings read .rrd files
pub fn rrd_archetypes(rrd: &std::path::Path) -> BTreeMap<String, BTreeSet<String>> {
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::log::{Chunk, LogMsg};
    let reader = std::io::BufReader::new(std::fs::File::open(rrd).unwrap());
    let mut found: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for msg in DecoderApp::decode_lazy(reader) {
        if let LogMsg::ArrowMsg(_, m) = msg.expect("a readable .rrd") {
            let chunk = Chunk::from_arrow_msg(&m).expect("a chunk");
            let entry = found.entry(chunk.entity_path().to_string()).or_default();
            entry.extend(
                chunk
                    .component_descriptors()
                    .filter_map(|d| d.archetype.map(|a| a.to_string())),
            );
        }
    }
    found
}

/// The views of the blueprint a `view` .rrd carries (its panels: a 3-D view, the plots).
#[allow(dead_code)]
pub fn rrd_view_count(rrd: &std::path::Path) -> usize {
    rrd_archetypes(rrd)
        .values()
        .filter(|a| a.iter().any(|x| x.ends_with("ViewBlueprint")))
        .count()
}

/// The synthetic truth of the identification and estimator tests: viking-vl1 (φ 18°, density,
/// K, δ = 0, c_a = c) with these k_c [N/m^(n+1)], k_φ [N/m^(n+2)], n and c [Pa], in no database.
#[allow(dead_code)]
pub mod truth {
    /// k_c.
    pub const KC: f64 = 1400.0;
    /// k_φ.
    pub const KPHI: f64 = 1.2e6;
    /// n.
    pub const N: f64 = 1.1;
    /// c.
    pub const COHESION: f64 = 1000.0;
    /// φ [deg] (viking-vl1's).
    pub const PHI_DEG: f64 = 18.0;

    /// The built-in soils with the truth appended as soil `id`.
    pub fn soils_toml(id: &str) -> String {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/soils.toml")).unwrap();
        text + &format!(
            r#"
[[soil]]
id = "{id}"
name = "Synthetic truth of the identification tests"
body = "mars"
kind = "simulant"
class = "mars-drift"
confidence = "assumption"
source = "assumption: synthetic soil, viking-vl1 with other kc, kphi, n and c"
cohesion_pa = {COHESION:?}
friction_angle_deg = {PHI_DEG:?}
bulk_density_kg_m3 = 1150.0
kc = {KC:?}
kphi = {KPHI:?}
n = {N:?}
shear_modulus_k_m = 0.018
k_ref_plate_area_m2 = 0.01
soil_tool_friction_deg = 0.0
adhesion_pa = {COHESION:?}
"#
        )
    }
}
