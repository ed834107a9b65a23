"""affmap serve --robot ros against rosmaster + sim_pr2_node: a served run
over ROS iterates; when the robot's node dies (camera silent, primitive
server gone) the run is paused (not failed, not crashed) with the robot's
error; the robot stays its own while that run is
live; once the camera is back, resume continues it and stop ends it.

    serve_over_ros_test.py AFFMAP SIM_PR2_NODE SOURCE_DIR"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_session import RosSession  # noqa: E402

ROOT = sys.argv[3] if len(sys.argv) > 3 else "."
sys.path.insert(0, os.path.join(ROOT, "tests", "server", "api"))
try:
    from affmap_server import Server, remove_temporary  # noqa: E402
except ImportError as e:
    print("skipped: %s (python3-requests and python3-websockets: scripts/setup)" % e)
    sys.exit(77)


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
