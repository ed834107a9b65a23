"""affmap serve --robot ros against rosmaster + sim_pr2_node: a served run
over ROS iterates; paused, its live relevance map goes on scoring the
camera's newest views (WebSocket value frames flagged live, and RViz's
/affmap/relevance); when the robot's node dies (camera silent, primitive
server gone) the run is paused (not failed, not crashed) with the robot's
error; the robot stays its own while that run is
live; once the camera is back, resume continues it and stop ends it.

    serve_over_ros_test.py AFFMAP SIM_PR2_NODE SOURCE_DIR"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_session import RosSession  # noqa: E402

ROOT = sys.argv[3] if len(sys.argv) > 3 else "."
sys.path.insert(0, os.path.join(ROOT, "tests", "server", "api"))
try:
    from affmap_server import Server, live_maps, remove_temporary  # noqa: E402
except ImportError as e:
    print("skipped: %s (python3-requests and python3-websockets: scripts/setup)" % e)
    sys.exit(77)


def check_live_map(server, ros, rid):
    """Paused, the run's live map keeps scoring the newest views."""
    r = server.post("/api/runs/%d/pause" % rid)
    assert r.status_code in (200, 202), r.text
    paused = server.wait_for(rid, lambda s: s["status"] == "paused", timeout=90, what="paused by the operator")
    # The live map also runs while the robot moves: the first subscription's
    # newest map may be one scored during the iteration the pause ended.
    def after(live):
        return [f for f in live if f["iteration"] == paused["iteration"] + 1]
    frames, live = live_maps(server, rid, lambda live: len(after(live)) >= 5)
    assert len(after(live)) >= 5, [(f["sequence"], f["iteration"], f["flags"]) for f in frames]
    sequences = [f["sequence"] for f in live]
    assert sequences == sorted(sequences) and len(set(sequences)) == len(sequences), sequences
    iterations = [f["iteration"] for f in live]
    assert iterations == sorted(iterations) and set(iterations) <= {paused["iteration"], paused["iteration"] + 1}, \
        iterations
    assert all(f["target_segment"] == -1 and f["n"] > 50 for f in live), live[-1]
    topic = ros.run(["rostopic", "echo", "-n", "1", "--noarr", "/affmap/relevance/header"], timeout=30)
    assert topic.returncode == 0 and "frame_id" in topic.stdout, topic.stdout + topic.stderr
    r = server.post("/api/runs/%d/resume" % rid)
    assert r.status_code == 200, r.text


def main():
    affmap, node = sys.argv[1:3]
    config = os.path.join(ROOT, "configs", "ros", "pr2.json")
    with RosSession() as ros:
        camera = ros.start([node, "--cloud-rate", "10", "--config", config], "node.log")
        os.environ.update(ros.env)  # the server is a child in the session's environment
        server = Server(affmap, extra=["--robot", "ros:" + config]).start()
        try:
            r = server.post("/api/runs", {"preset": "push", "config": {"iterations": 200}, "start": True})
            assert r.status_code == 201, r.text
            rid = r.json()["id"]
            assert r.json()["robot"].startswith("ros"), r.json()
            first = server.wait_for(rid, lambda s: s["iteration"] >= 1, timeout=120, what="an iteration over ROS")
            other = server.post("/api/runs", {"preset": "push", "config": {"iterations": 5}, "start": True})
            assert other.status_code == 409 and "driven by run %d" % rid in other.text, other.text
            check_live_map(server, ros, rid)

            camera.terminate()
            camera.wait(timeout=10)
            paused = server.wait_for(rid, lambda s: s["status"] == "paused", timeout=60, what="paused by the fault")
            assert paused["status_reason"].startswith("robot:"), paused
            # Whichever the run met first: the silent camera or the gone primitive server.
            assert "cloud" in paused["status_reason"] or "action server" in paused["status_reason"], paused
            assert server.get("/api/health").status_code == 200

            ros.start([node, "--cloud-rate", "10", "--config", config], "node2.log")
            r = server.post("/api/runs/%d/resume" % rid)
            assert r.status_code == 200, r.text
            server.wait_for(rid, lambda s: s["iteration"] >= paused["iteration"] + 1, timeout=120,
                            what="an iteration after the camera came back")
            r = server.post("/api/runs/%d/stop" % rid)
            assert r.status_code == 202, r.text
            stopped = server.wait_for(rid, lambda s: s["status"] == "stopped", timeout=90, what="stopped")
            rows = server.get("/api/runs/%d/metrics" % rid).json()["rows"]
            assert [x["iteration"] for x in rows] == list(range(1, stopped["iteration"] + 1)), rows
            assert all(x["balanced_accuracy"] is None for x in rows)  # no ground truth over ROS
        finally:
            server.stop()
    print("serve over ROS: iterated from %d, paused when its node died, resumed, stopped; 1 passed" %
          first["iteration"])


if __name__ == "__main__":
    try:
        main()
    except BaseException:
        remove_temporary(keep=True)  # the server's log and database
        raise
    remove_temporary()
