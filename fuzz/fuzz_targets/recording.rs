//! A recording (finished, truncated or damaged): read, every message streamed, and each
//! payload on a known topic decoded with the message definition the writer uses.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbed_sim::sim::msgs::{self, topic};
use testbed_sim::sim::replay::Replay;

fuzz_target!(|data: &[u8]| {
    let Ok(replay) = Replay::read(data, std::path::Path::new("fuzz.mcap")) else {
        return;
    };
    let _ = (replay.duration_s(), replay.recovered_note(), replay.attachment_text("scenario.toml"));
    for m in replay.messages() {
        let Ok(m) = m else { break };
        let d = &m.data[..];
        let _ = match m.channel.topic.as_str() {
            topic::TF => msgs::decode::<msgs::TfMessage>(d).map(drop),
            topic::FT_SENSOR => msgs::decode::<msgs::WrenchStamped>(d).map(drop),
            topic::POTENTIOMETER => msgs::decode::<msgs::Potentiometer>(d).map(drop),
            topic::CARRIAGE => msgs::decode::<msgs::Carriage>(d).map(drop),
            topic::MOCAP => msgs::decode::<msgs::MocapMarkers>(d).map(drop),
            topic::SOIL_CONTACT => msgs::decode::<msgs::SoilContact>(d).map(drop),
            topic::LOAD_CELL => msgs::decode::<msgs::LoadCell>(d).map(drop),
            topic::SOIL_HEIGHT_FIELD => msgs::decode::<msgs::SoilHeightField>(d).map(drop),
            _ => Ok(()),
        };
    }
});
