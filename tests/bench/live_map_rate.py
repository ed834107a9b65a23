"""The live relevance map's rate over ROS: `affmap serve --robot ros` against
its own rosmaster and sim_pr2_node (the camera at --cloud-rate), a push run
started, then paused after its first iteration; for --seconds, the rate of
/affmap/relevance (`rostopic hz`) and of the live value frames a WebSocket
subscriber receives, and the live map's delivery latency (capture → received).

    live_map_rate.py AFFMAP SIM_PR2_NODE SOURCE_DIR [--seconds S] [--cloud-rate HZ] [--supervoxels pcl|organised]
                     [--live-map-supervoxels organised|run]
                     [--running N [--pacing X]]"""
import argparse
import asyncio
import os
import re
import statistics
import struct
import sys
import time

ROOT = sys.argv[3] if len(sys.argv) > 3 else "."
sys.path.insert(0, os.path.join(ROOT, "tests", "robot", "ros"))
sys.path.insert(0, os.path.join(ROOT, "tests", "server", "api"))
from ros_session import RosSession  # noqa: E402
from affmap_server import Server, map_frames  # noqa: E402


async def subscriber(server, rid, seconds, max_points):
    """(time, capture -> received ms) of each live value frame; the header
    only is read: the client must not be what limits the rate."""
    out = []
    for at, received, raw in await map_frames(server, rid, seconds, max_points=max_points):
        magic, _, flags, _, _, _, _, _, published = struct.unpack_from("<4sBBHqqQII", raw, 0)
        if magic == b"AFV2" and flags & 1:
            out.append((at, (received - published) % (1 << 32)))
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("affmap")
    p.add_argument("node")
    p.add_argument("root")
    p.add_argument("--seconds", type=float, default=20)
    p.add_argument("--cloud-rate", type=float, default=30)
    p.add_argument("--max-points", type=int, default=1000000)
    p.add_argument("--running", type=int, default=0,
                   help="instead: the wall time of this many iterations of a running run, and its live maps")
    p.add_argument("--live-map-hz", default="30", help="affmap serve --live-map-hz")
    p.add_argument("--no-subscriber", action="store_true", help="with --running: nobody watches the maps")
    p.add_argument("--pacing", type=float, default=0,
                   help="sim_pr2_node --pacing (with --running: the motions take this times their time, "
                        "and the camera streams them)")
    p.add_argument("--supervoxels", default="", help="perception.supervoxels.method of the run (default: the preset's)")
    p.add_argument("--live-map-supervoxels", default="organised",
                   help="affmap serve --live-map-supervoxels: organised (the default) or run (the run's own)")
    a = p.parse_args()
    config = os.path.join(a.root, "configs", "ros", "pr2.json")
    with RosSession() as ros:
        ros.start([a.node, "--cloud-rate", str(a.cloud_rate), "--config", config, "--pacing", str(a.pacing)],
                  "node.log")
        os.environ.update(ros.env)
        server = Server(a.affmap, extra=["--robot", "ros:" + config, "--live-map-hz", a.live_map_hz,
                                           "--live-map-supervoxels", a.live_map_supervoxels]).start()
        try:
            overrides = {"iterations": 300}
            what = "run %s, live map %s" % (a.supervoxels or "the preset's", a.live_map_supervoxels)
            if a.supervoxels:
                overrides["perception"] = {"supervoxels": {"method": a.supervoxels}}
            r = server.post("/api/runs", {"preset": "push", "config": overrides, "start": True})
            assert r.status_code == 201, r.text
            rid = r.json()["id"]
            server.wait_for(rid, lambda s: s["iteration"] >= 1, timeout=180, what="a first iteration")
            if a.running:
                start = time.monotonic()
                first = server.run(rid)["iteration"]
                frames = asyncio.run(subscriber(server, rid, 0.5, a.max_points))  # warm the subscription
                async def watch():
                    seen = []
                    while server.run(rid)["iteration"] < first + a.running:
                        if a.no_subscriber:
                            await asyncio.sleep(0.2)
                        else:
                            seen += await subscriber(server, rid, 2, a.max_points)
                    return seen
                frames = asyncio.run(watch())
                wall = time.monotonic() - start
                print("running push run over ROS, pacing %g, live map %s Hz (supervoxels: %s): %d iterations in %.1f s "
                      "(%.2f s each), %d live maps meanwhile"
                      % (a.pacing, a.live_map_hz, what, a.running, wall, wall / a.running,
                         len(frames)))
                return
            assert server.post("/api/runs/%d/pause" % rid).status_code in (200, 202)
            server.wait_for(rid, lambda s: s["status"] == "paused", timeout=120, what="paused")
            hz = ros.start(["timeout", "-s", "INT", str(a.seconds), "rostopic", "hz", "-w", "1000",
                            "/affmap/relevance"], "hz.log")
            frames = asyncio.run(subscriber(server, rid, a.seconds, a.max_points))
            hz.wait(timeout=a.seconds + 30)
            text = open(os.path.join(ros.dir, "hz.log")).read()
            rates = [float(x) for x in re.findall(r"average rate: ([0-9.]+)", text)]
            if len(frames) >= 2:
                span = frames[-1][0] - frames[0][0]
                ws_rate = (len(frames) - 1) / span if span > 0 else 0
                latency = sorted(ms for _, ms in frames)
                p95 = latency[min(len(latency) - 1, int(0.95 * len(latency)))]
                print("live map (supervoxels: %s), paused run, camera %.0f Hz, WebSocket at %s points: %.1f live maps/s "
                      "(%d in %.0f s), capture -> received median %.0f ms, p95 %.0f ms"
                      % (what, a.cloud_rate, "every" if a.max_points >= 1000000 else a.max_points, ws_rate,
                         len(frames), a.seconds, statistics.median(latency), p95))
            else:
                print("live map: %d live maps in %.0f s" % (len(frames), a.seconds))
            print("rostopic hz /affmap/relevance: %s Hz (last average over the run: %s)"
                  % (", ".join("%.1f" % x for x in rates[-3:]) or "none", "%.1f" % rates[-1] if rates else "-"))
            stats = [line for line in server.log().splitlines() if "live map" in line]
            for line in stats[-3:]:
                print("  server: " + line)
        finally:
            server.stop()


if __name__ == "__main__":
    main()
