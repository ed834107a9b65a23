#!/usr/bin/env python3
"""End to end over ROS: a master on a free port, sim_pr2_node, and
`affmap run --robot ros` for a short push run. The run must finish, every
sample must be labelled by the detector from the observations that came
over ROS, and the metrics must be null (no ground truth over ROS).

With "truth", both sides use configs/ros/sim_pr2.json, whose truth_topic
carries the simulator's ground truth for the metrics (never the learner's
observations): then the metrics are numbers.

usage: run_over_ros_test.py AFFMAP SIM_PR2_NODE SOURCE_DIR [truth]
"""
import csv
import json
import os
import struct
import subprocess
import sys
import textwrap

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_session import RosSession  # noqa: E402


# A subscriber in its own process (rospy reads ROS_MASTER_URI at start):
# raw messages (AnyMsg, no Python message packages needed) of the maps the
# run publishes for RViz; prints "topic type width" per message received.
MAP_LISTENER = textwrap.dedent("""
    import struct, sys, threading, rospy
    rospy.init_node("map_listener", anonymous=True, disable_signals=True)
    lock = threading.Lock()  # one callback thread per subscription
    def on(topic):
        def cb(m):
            kind = m._connection_header["type"]
            width = -1
            if kind == "sensor_msgs/PointCloud2":
                b = m._buff
                frame = struct.unpack_from("<I", b, 12)[0]
                width = struct.unpack_from("<I", b, 16 + frame + 4)[0]
            with lock:
                sys.stdout.write(f"{topic} {kind} {width}\\n")
                sys.stdout.flush()
        return cb
    subs = [rospy.Subscriber(t, rospy.AnyMsg, on(t)) for t in sys.argv[1:]]
    rospy.spin()
""")


def main():
    affmap, node, source = sys.argv[1:4]
    with_truth = sys.argv[4:] == ["truth"]
    ros_config = os.path.join(source, "configs/ros", "sim_pr2.json" if with_truth else "pr2.json")
    iterations = 4
    with RosSession() as ros:
        # The run measures push: the node simulates the truth of push alone.
        node_process = ros.start([node, "--cloud-rate", "10", "--config", ros_config, "--truth", "push"], "node.log")
        listener = ros.start(["/usr/bin/python3", "-c", MAP_LISTENER, "/affmap/relevance", "/affmap/choice",
                              "/affmap/affordances", "/affmap/target"], "maps.log")
        out = os.path.join(ros.dir, "out")
        run = ros.run(
            [affmap, "run", "--config", os.path.join(source, "configs/experiments/push.json"),
             "--robot", "ros:" + ros_config,
             "--iterations", str(iterations), "--out", out])
        assert run.returncode == 0, run.stderr
        with open(os.path.join(out, "samples.csv")) as f:
            samples = list(csv.DictReader(f))
        assert len(samples) == iterations, samples
        for s in samples:
            assert s["primitive"] == "push", s
            assert s["outcome"] in ("executed", "unreachable"), s
            if s["outcome"] == "executed":
                # Labelled by the detector, or left unlabelled where it could
                # not decide (the target hidden after the push, say).
                decided = s["source"] == "detector" and s["label"] in ("0", "1")
                assert decided or (s["label"] == "" and s["reason"].startswith("effect undecided")), s
            if not with_truth:
                assert s["truth"] == "", s  # no ground truth over ROS without a truth topic
        executed = [s for s in samples if s["outcome"] == "executed"]
        assert executed, "no push was executed over ROS"
        assert any(s["label"] in ("0", "1") for s in executed), "no push over ROS was labelled"
        with open(os.path.join(out, "metrics.csv")) as f:
            metrics = list(csv.DictReader(f))
        assert len(metrics) == iterations
        if with_truth:
            assert all(0.0 <= float(m["balanced_accuracy"]) <= 1.0 for m in metrics), metrics
            assert all(s["truth"] in ("0", "1") for s in executed), executed
        else:
            assert all(m["precision"] == "" and m["balanced_accuracy"] == "" for m in metrics), metrics
        assert all(float(m["segments"]) > 50 for m in metrics), metrics
        with open(os.path.join(out, "run.json")) as f:
            text = json.dumps(json.load(f))
        assert '"kind": "ros"' in text and "/kinect2/qhd/points" in text, text
        assert node_process.poll() is None, "sim_pr2_node died"
        # The maps went out for RViz and reached a subscriber.
        listener.terminate()
        listener.wait(timeout=10)
        received = [line.split() for line in open(os.path.join(ros.dir, "maps.log")) if line.startswith("/affmap/")]
        topics = {r[0] for r in received}
        assert {"/affmap/relevance", "/affmap/choice", "/affmap/target"} <= topics, received
        assert all(r[1] == ("geometry_msgs/PointStamped" if r[0] == "/affmap/target" else "sensor_msgs/PointCloud2")
                   for r in received), received
        assert all(int(r[2]) > 50 for r in received if r[0] == "/affmap/relevance"), received
    print(f"run over ROS{' with truth' if with_truth else ''}: {iterations} iterations, {len(executed)} executed; 1 passed, 0 failed")


if __name__ == "__main__":
    main()
