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
import socket
import subprocess
import sys
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_master(env, deadline):
    while time.monotonic() < deadline:
        probe = subprocess.run(["rosnode", "list"], env=env, capture_output=True, text=True)
        if probe.returncode == 0:
            return
        time.sleep(0.1)
    raise SystemExit("rosmaster did not answer")


def main():
    affmap, node, source = sys.argv[1:4]
    iterations = 4
    with tempfile.TemporaryDirectory(prefix="affmap-ros-run-") as tmp:
        env = dict(os.environ)
        env.update(ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}", ROS_IP="127.0.0.1",
                   ROS_HOME=tmp, ROS_LOG_DIR=os.path.join(tmp, "log"))
        env.pop("ROS_HOSTNAME", None)
        port = env["ROS_MASTER_URI"].rsplit(":", 1)[1]
        children = []
        try:
            children.append(subprocess.Popen(["/usr/bin/rosmaster", "--core", "-p", port], env=env,
                                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            wait_for_master(env, time.monotonic() + 20)
            node_log = open(os.path.join(tmp, "node.log"), "w")
            children.append(subprocess.Popen([node, "--cloud-rate", "10"], env=env, stdout=node_log,
                                             stderr=subprocess.STDOUT))
            out = os.path.join(tmp, "out")
            run = subprocess.run(
                [affmap, "run", "--config", os.path.join(source, "configs/experiments/push.json"),
                 "--robot", "ros:" + os.path.join(source, "configs/ros/pr2.json"),
                 "--iterations", str(iterations), "--out", out],
                env=env, capture_output=True, text=True, timeout=240)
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
                description = json.load(f)
            text = json.dumps(description)
            assert '"kind": "ros"' in text and "/kinect2/qhd/points" in text, text
            assert children[1].poll() is None, "sim_pr2_node died"
        finally:
            for child in reversed(children):
                child.terminate()
                try:
                    child.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()
    print(f"run over ROS: {iterations} iterations, {len(executed)} executed; 1 passed, 0 failed")


if __name__ == "__main__":
    main()
