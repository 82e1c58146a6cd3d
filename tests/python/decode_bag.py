"""Independent check of a glissade bag with the `mcap` and `mcap-ros2-support` packages:
every channel decodes with its embedded ros2msg schema, the counts match the summary
statistics, and a few values are physically sane. Exit status 0 on success."""

import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

EXPECTED = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/imu": "sensor_msgs/msg/Imu",
    "/odom": "nav_msgs/msg/Odometry",
    "/wrench/LF_foot": "geometry_msgs/msg/WrenchStamped",
    "/wrench/RF_foot": "geometry_msgs/msg/WrenchStamped",
    "/wrench/LH_foot": "geometry_msgs/msg/WrenchStamped",
    "/wrench/RH_foot": "geometry_msgs/msg/WrenchStamped",
    "/wrench/belly": "geometry_msgs/msg/WrenchStamped",
    "/controller": "glissade_msgs/msg/ControllerState",
}


def main(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == "ros2", header.profile
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert topics == EXPECTED, topics
        for c in summary.channels.values():
            assert c.message_encoding == "cdr" and summary.schemas[c.schema_id].encoding == "ros2msg"
        counts = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            stamp = decoded.header.stamp.sec + 1e-9 * decoded.header.stamp.nanosec
            assert abs(stamp * 1e9 - message.log_time) < 2, (channel.topic, stamp, message.log_time)
            if channel.topic == "/joint_states":
                assert len(decoded.name) == 12 and decoded.name[0] == "LF_HAA", decoded.name
                assert all(math.isfinite(v) for v in decoded.position + decoded.velocity + decoded.effort)
            if channel.topic == "/odom":
                q = decoded.pose.pose.orientation
                assert abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0) < 1e-9
                assert len(decoded.pose.covariance) == 36
            if channel.topic == "/controller":
                assert decoded.mode in ("walk", "slide") and len(decoded.gait_phase) == 4
        stats = summary.statistics.channel_message_counts
        for cid, channel in summary.channels.items():
            assert counts[channel.topic] == stats[cid], (channel.topic, counts[channel.topic], stats[cid])
        assert len(set(counts.values())) == 1, counts
    print(f"decoded {sum(counts.values())} messages on {len(counts)} channels")


if __name__ == "__main__":
    main(sys.argv[1])
