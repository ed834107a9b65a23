#!/usr/bin/env python3
"""A session over ROS recorded with `affmap bag record`, then replayed
offline with `affmap run --robot bag:FILE` under the same config and seed:
the replay segments the recorded clouds anew, makes the same choices and
gets the recorded outcomes, so its samples equal the live run's.

usage: bag_replay_test.py AFFMAP SIM_PR2_NODE SOURCE_DIR
"""
import csv
import json
import os
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_session import RosSession  # noqa: E402


def samples(folder):
    with open(os.path.join(folder, "samples.csv")) as f:
        return list(csv.DictReader(f))


def main():
    affmap, node, source = sys.argv[1:4]
    config = os.path.join(source, "configs/experiments/push.json")
    iterations = 3
    with RosSession() as ros:
        bag = os.path.join(ros.dir, "session.bag")
        ros.start([node, "--cloud-rate", "5"], "node.log")
        recorder = ros.start([affmap, "bag", "record", "--out", bag], "record.log")
        time.sleep(1.0)  # the recorder's subscriptions connect
        live = os.path.join(ros.dir, "live")
        run = ros.run([affmap, "run", "--config", config, "--robot", "ros", "--iterations", str(iterations),
                       "--out", live])
        assert run.returncode == 0, run.stderr
        recorder.send_signal(signal.SIGINT)
        assert recorder.wait(timeout=30) == 0, open(os.path.join(ros.dir, "record.log")).read()
        log = open(os.path.join(ros.dir, "record.log")).read()
        counts = dict((name, int(n)) for n, name in
                      (part.split(" ", 1) for part in log.strip().splitlines()[-1].split(": ", 1)[1].split(", ")))
        assert counts["goals"] >= iterations and counts["results"] == counts["goals"], counts
        assert counts["observed"] >= iterations and counts["clouds"] > counts["observed"], counts

        replay = os.path.join(ros.dir, "replay")
        run = ros.run([affmap, "run", "--config", config, "--robot", "bag:" + bag, "--iterations",
                       str(iterations), "--out", replay])
        assert run.returncode == 0, run.stderr
        recorded, replayed = samples(live), samples(replay)
        assert len(replayed) == iterations
        keys = ("iteration", "segment", "target_x", "target_y", "target_z", "outcome", "label", "source")
        for a, b in zip(recorded, replayed):
            assert {k: a[k] for k in keys} == {k: b[k] for k in keys}, (a, b)
        with open(os.path.join(replay, "run.json")) as f:
            assert '"kind": "bag"' in json.dumps(json.load(f))

        # A different seed chooses other targets: the bag cannot act there.
        other = os.path.join(ros.dir, "other")
        run = ros.run([affmap, "run", "--config", config, "--robot", "bag:" + bag, "--iterations", "1",
                       "--seed", "7", "--out", other])
        assert run.returncode == 0, run.stderr
        first = samples(other)[0]
        assert first["outcome"] == "failed" and "recorded action 1 was a push" in first["reason"], first
    print(f"bag replay: {iterations} iterations equal the live run's; 1 passed, 0 failed")


if __name__ == "__main__":
    main()
