#!/usr/bin/env python3
"""End to end over ROS: a master on a free port, sim_pr2_node, and
`affmap run --robot ros` for a short push run. The run must finish, every
sample must be labelled by the detector from the observations that came
over ROS, and the metrics must be null (no ground truth over ROS).

usage: run_over_ros_test.py AFFMAP SIM_PR2_NODE SOURCE_DIR
"""
import csv
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_session import RosSession  # noqa: E402


def main():
    affmap, node, source = sys.argv[1:4]
    iterations = 4
    with RosSession() as ros:
        node_process = ros.start([node, "--cloud-rate", "10"], "node.log")
        out = os.path.join(ros.dir, "out")
        run = ros.run(
            [affmap, "run", "--config", os.path.join(source, "configs/experiments/push.json"),
             "--robot", "ros:" + os.path.join(source, "configs/ros/pr2.json"),
             "--iterations", str(iterations), "--out", out])
        assert run.returncode == 0, run.stderr
        with open(os.path.join(out, "samples.csv")) as f:
            samples = list(csv.DictReader(f))
        assert len(samples) == iterations, samples
        for s in samples:
            assert s["primitive"] == "push", s
            assert s["outcome"] in ("executed", "unreachable"), s
            if s["outcome"] == "executed":
                assert s["source"] == "detector" and s["label"] in ("0", "1"), s
            assert s["truth"] == "", s  # the learner's side never sees a truth
        executed = [s for s in samples if s["outcome"] == "executed"]
        assert executed, "no push was executed over ROS"
        with open(os.path.join(out, "metrics.csv")) as f:
            metrics = list(csv.DictReader(f))
        assert len(metrics) == iterations
        assert all(m["precision"] == "" and m["balanced_accuracy"] == "" for m in metrics), metrics
        assert all(float(m["segments"]) > 50 for m in metrics), metrics
        with open(os.path.join(out, "run.json")) as f:
            text = json.dumps(json.load(f))
        assert '"kind": "ros"' in text and "/kinect2/qhd/points" in text, text
        assert node_process.poll() is None, "sim_pr2_node died"
    print(f"run over ROS: {iterations} iterations, {len(executed)} executed; 1 passed, 0 failed")


if __name__ == "__main__":
    main()
