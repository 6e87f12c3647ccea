"""Reads a `testbed-sim rover run` recording with the standard Python MCAP tools only (no
project code): every message of every channel must decode with mcap-ros2-support, every topic
the rover's recording promises must be there, and the content must hang together (one foot per
leg, three joints per leg, a slip only on a loaded stance foot, the tether's pull rising through
its levels, footprints only below or above the surface where feet have been).

Usage: python check_rover_recording.py RUN.mcap
"""
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

EXPECTED = {
    "/tf": "tf2_msgs/msg/TFMessage",
    "/rover/soil/height_field": "testbed_msgs/msg/SoilHeightField",
    "/rover/joint_states": "sensor_msgs/msg/JointState",
    "/rover/feet": "testbed_msgs/msg/RoverFeet",
    "/rover/tether/load_cell": "testbed_msgs/msg/TetherLoadCell",
    "/rover/status": "testbed_msgs/msg/RoverStatus",
}


def stamp(header):
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def check_feet(decoded, legs):
    assert len(decoded.feet) == legs, (len(decoded.feet), legs)
    assert decoded.equal_share_n > 0.0
    for f in decoded.feet:
        assert f.name.endswith("_foot"), f.name
        assert all(math.isfinite(v) for v in (f.position_m.x, f.force_n.z, f.sinkage_m)), f
        assert f.sinkage_m >= 0.0, f
        # A slip is only defined for a loaded foot in stance (NaN otherwise).
        if not (f.loaded and f.planned_stance):
            assert math.isnan(f.stance_slip), f
        if f.loaded:
            assert f.force_n.z > 0.0, f


def main(path):
    counts, legs, links = {}, None, None
    pulls, loaded_seen, footprint = [], 0, 0
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert schemas == EXPECTED, schemas
        attachments = {a.name for a in reader.iter_attachments()}
        assert any(a.endswith(".urdf") for a in attachments), attachments
        assert any(a.endswith(".toml") for a in attachments), attachments
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        assert "run" in metadata and "rover" in metadata, metadata.keys()
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            if topic == "/tf":
                links = links or len(decoded.transforms)
                assert len(decoded.transforms) == links and links > 0
                for t in decoded.transforms:
                    q = t.transform.rotation
                    assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 1e-9, q
                ns = stamp(decoded.transforms[0].header)
            else:
                ns = stamp(decoded.header)
            assert ns == message.log_time, (topic, ns, message.log_time)
            if topic == "/rover/joint_states":
                n = len(decoded.name)
                assert n % 3 == 0 and len(decoded.position) == n and len(decoded.velocity) == n
                # No joint torque is measured (see the schema's comment).
                assert len(decoded.effort) == 0
                assert all(math.isfinite(v) for v in decoded.position)
                legs = legs or n // 3
                assert legs == n // 3
            if topic == "/rover/feet":
                check_feet(decoded, legs or len(decoded.feet))
                loaded_seen += sum(f.loaded for f in decoded.feet)
            if topic == "/rover/tether/load_cell":
                assert decoded.pull_n >= 0.0 and decoded.fraction_of_weight >= 0.0
                pulls.append(decoded.pull_n)
            if topic == "/rover/status":
                assert decoded.gait in ("wave", "ripple", "tripod"), decoded.gait
                assert decoded.loaded_feet <= (legs or 64) and decoded.planned_stance <= (legs or 64)
                assert math.isfinite(decoded.body_height_m) and decoded.body_height_m > 0.0
            if topic == "/rover/soil/height_field":
                assert decoded.node_spacing_m > 0.0
                for p in decoded.nodes_m:
                    assert all(math.isfinite(v) for v in (p.x, p.y, p.z)) and p.z != 0.0, p
                footprint = max(footprint, len(decoded.nodes_m))
    for topic in EXPECTED:
        if topic == "/rover/soil/height_field" and "soil" not in metadata:
            continue
        assert counts.get(topic, 0) > 0, f"no messages on {topic}"
    # The tether's levels rise: its pull never falls.
    assert all(b >= a for a, b in zip(pulls, pulls[1:])), "the tether's pull fell"
    assert loaded_seen > 0, "no foot was ever loaded"
    assert "soil" not in metadata or footprint > 0, "the rover walked the soil and left no footprint"
    total = sum(counts.values())
    print(f"{path}: {total} messages decoded with mcap-ros2-support, {legs} legs, {links} links: "
          + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))


if __name__ == "__main__":
    main(sys.argv[1])
