"""Reads a testbed-sim recording with the standard Python MCAP tools only (no project code):
every message of every channel must decode with mcap-ros2-support, and every topic the
simulator promises must be there with plausible content.

Usage: python check_recording.py RUN.mcap [--expect-estimate]
(--expect-estimate: the run had an [estimator], so /testbed/estimate must be there too.)
"""
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

EXPECTED = {
    "/tf": "tf2_msgs/msg/TFMessage",
    "/testbed/ft_sensor": "geometry_msgs/msg/WrenchStamped",
    "/testbed/leg/potentiometer": "testbed_msgs/msg/Potentiometer",
    "/testbed/carriage": "testbed_msgs/msg/Carriage",
    "/testbed/mocap/markers": "testbed_msgs/msg/MocapMarkers",
    "/testbed/soil/contact": "testbed_msgs/msg/SoilContact",
    "/testbed/carriage/load_cell": "testbed_msgs/msg/LoadCell",
    "/testbed/soil/height_field": "testbed_msgs/msg/SoilHeightField",
}
# Recorded only by a scenario with an [estimator].
OPTIONAL = {
    "/testbed/estimate": "testbed_msgs/msg/SoilEstimate",
}


def main(path, expect_estimate=False):
    counts = {}
    deepest, footprint = 0.0, 0

    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        for topic, ty in EXPECTED.items():
            assert schemas.get(topic) == ty, f"{topic}: schema {schemas.get(topic)!r}, expected {ty}"
        for topic, ty in OPTIONAL.items():
            assert schemas.get(topic) in (None, ty), f"{topic}: schema {schemas.get(topic)!r}, expected {ty}"
        attachments = {a.name for a in reader.iter_attachments()}
        assert "testbed.urdf" in attachments, attachments
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        assert "soil" in metadata and "cohesion_pa" in metadata["soil"], metadata.keys()
        delta = math.radians(float(metadata["soil"]["soil_tool_friction_deg"]))

        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            stamp_ns = None
            if channel.topic == "/tf":
                assert len(decoded.transforms) == 6, len(decoded.transforms)
                t = decoded.transforms[0]
                stamp_ns = t.header.stamp.sec * 10**9 + t.header.stamp.nanosec
                q = t.transform.rotation
                assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 1e-3
            else:
                stamp_ns = decoded.header.stamp.sec * 10**9 + decoded.header.stamp.nanosec
            assert stamp_ns == message.log_time, (channel.topic, stamp_ns, message.log_time)
            if channel.topic == "/testbed/ft_sensor":
                assert math.isfinite(decoded.wrench.force.z)
            if channel.topic == "/testbed/soil/contact":
                # The sole only pushes; the one pull is the face's friction on a foot being
                # lifted out, at most the draught's vertical reaction Fd |cot(rake + delta)|.
                a = decoded.rake_rad + delta
                pull = abs(decoded.draught_fd_n * math.cos(a) / math.sin(a)) if math.sin(a) != 0.0 else 0.0
                assert decoded.sinkage_m >= 0.0 and decoded.normal_n >= -pull - 1e-9, (stamp_ns, decoded.normal_n, pull)
                # Passivity as recorded: from the unloaded start, the soil's work on the foot
                # plus what it still stores never exceeds the explicit coupling's bound.
                excess = decoded.work_j + decoded.elastic_energy_j - decoded.slack_j
                assert excess <= 1e-12, (stamp_ns, excess)
                assert decoded.dissipation_j >= -decoded.slack_j - 1e-12
                deepest = max(deepest, decoded.plastic_sinkage_m)
            if channel.topic == "/testbed/soil/height_field":
                # The footprints: nodes below the surface only, never deeper than the foot
                # has pressed the soil so far.
                assert decoded.node_spacing_m > 0.0
                for p in decoded.nodes_m:
                    assert math.isfinite(p.x) and math.isfinite(p.y), p
                    assert -deepest - 1e-9 <= p.z < 0.0, (stamp_ns, p.z, deepest)
                footprint = max(footprint, len(decoded.nodes_m))

            if channel.topic == "/testbed/carriage/load_cell":
                assert math.isfinite(decoded.tow_force_n) and math.isfinite(decoded.bearing_friction_n)
            if channel.topic == "/testbed/mocap/markers":
                assert [m.name for m in decoded.markers] == ["carriage", "foot"]
            if channel.topic == "/testbed/estimate":
                assert list(decoded.names) == ["k_eq", "n", "tau_max_pa"], decoded.names
                assert all(math.isfinite(v) for v in decoded.values), decoded.values
                assert all(s >= 0.0 for s in decoded.sigmas), decoded.sigmas
                assert decoded.verdict in ("GO", "NO-GO", "UNDECIDED"), decoded.verdict
                assert decoded.innovation_chi2 >= 0.0 and math.isfinite(decoded.innovation_chi2)
                assert not decoded.lack_of_fit or decoded.verdict == "UNDECIDED"
    for topic in list(EXPECTED) + (list(OPTIONAL) if expect_estimate else []):
        assert counts.get(topic, 0) > 0, f"no messages on {topic}"
    assert deepest == 0.0 or footprint > 0, "the foot pressed the soil and left no footprint"
    total = sum(counts.values())
    print(f"{path}: {total} messages decoded with mcap-ros2-support: " + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))


if __name__ == "__main__":
    main(sys.argv[1], "--expect-estimate" in sys.argv[2:])
