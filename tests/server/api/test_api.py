#!/usr/bin/python3
"""Headless API tests over loopback against a real `affmap serve` on the
simulator (docs/api.md): runs driven over HTTP, watched over the WebSocket,
checked in the store.

    test_api.py --affmap build/affmap [unittest arguments]

Exits 77 (skipped) when python3-requests or python3-websockets is missing."""

import argparse
import asyncio
import http.client
import json
import os
import re
import signal
import sqlite3
import sys
import time
import unittest

try:
    import requests  # noqa: F401
    import websockets
    import websockets.exceptions
except ImportError as e:  # pragma: no cover
    print("skipped: %s (install python3-requests and python3-websockets: scripts/setup)" % e)
    sys.exit(77)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from affmap_server import Server, live_maps, parse_map, receive_until, remove_temporary, temporary_dir  # noqa: E402

AFFMAP = None
SOURCE = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def run_async(coroutine):
    return asyncio.run(asyncio.wait_for(coroutine, 240))


class ServerTest(unittest.TestCase):
    """One server for the class; each test makes its own runs."""

    extra = ()

    @classmethod
    def setUpClass(cls):
        # The web root and, outside it, a file that a symlink in it points to.
        outside = temporary_dir("affmap-web-")
        cls.web = os.path.join(outside, "web")
        os.makedirs(os.path.join(cls.web, "js"))
        with open(os.path.join(cls.web, "index.html"), "w") as f:
            f.write("<!doctype html><title>affmap</title>")
        with open(os.path.join(cls.web, "js", "app.js"), "w") as f:
            f.write("export const x = 1;\n")
        secret = os.path.join(outside, "secret.txt")
        with open(secret, "w") as f:
            f.write("outside the web root")
        os.symlink(secret, os.path.join(cls.web, "leak.txt"))
        cls.server = Server(AFFMAP, web=cls.web, extra=cls.extra).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def create(self, iterations=40, start=False, **config):
        body = {"preset": "push", "config": dict({"iterations": iterations}, **config), "start": start}
        r = self.server.post("/api/runs", body)
        self.assertEqual(r.status_code, 201, r.text)
        self.assertEqual(r.headers["Location"], "/api/runs/%d" % r.json()["id"])
        return r.json()

    def db(self):
        return sqlite3.connect("file:%s?mode=ro" % self.server.db, uri=True, timeout=10)


class AccessTest(ServerTest):
    def test_health_needs_the_token(self):
        s = self.server
        r = requests.get(s.url + "/api/health", timeout=10)
        self.assertEqual(r.status_code, 401)
        self.assertEqual(r.json()["error"], "unauthorized")
        self.assertIn("no token", r.json()["detail"])
        r = s.get("/api/health", token="wrong-token-123")
        self.assertEqual(r.status_code, 401)
        self.assertIn("wrong", r.json()["detail"])
        r = s.get("/api/health")
        self.assertEqual(r.status_code, 200)
        self.assertEqual(r.json()["status"], "ok")
        self.assertEqual(r.json()["robot"], "sim")

    def test_query_token_is_refused_on_the_api(self):
        r = requests.get(self.server.url + "/api/health?token=" + self.server.token, timeout=10)
        self.assertEqual(r.status_code, 401)

    def test_cookie_set_from_the_address_opens_the_api(self):
        s = self.server
        session = requests.Session()
        r = session.get(s.url + "/?token=" + s.token, allow_redirects=False, timeout=10)
        self.assertEqual(r.status_code, 302)
        self.assertEqual(r.headers["Location"], "/")
        self.assertIn("HttpOnly", r.headers["Set-Cookie"])
        self.assertIn("SameSite=Strict", r.headers["Set-Cookie"])
        self.assertEqual(session.get(s.url + "/api/health", timeout=10).status_code, 200)
        # The page's own options stay in the address it reloads.
        r = requests.get(s.url + "/?renderer=canvas&token=" + s.token + "&x=1", allow_redirects=False, timeout=10)
        self.assertEqual(r.status_code, 302)
        self.assertEqual(r.headers["Location"], "/?renderer=canvas&x=1")
        bad = requests.get(s.url + "/?token=nope", allow_redirects=False, timeout=10)
        self.assertEqual(bad.status_code, 302)
        self.assertEqual(bad.headers["Location"], "/#token-rejected")
        self.assertNotIn("Set-Cookie", bad.headers)

    def test_websocket_needs_the_token(self):
        async def go():
            with self.assertRaises(websockets.exceptions.InvalidStatusCode) as e:
                async with websockets.connect(self.server.ws_url(), subprotocols=["affmap.v1"], open_timeout=10):
                    pass
            self.assertEqual(e.exception.status_code, 401)
            with self.assertRaises(websockets.exceptions.InvalidStatusCode) as e:
                async with self.server.connect(token="wrong-token-123"):
                    pass
            self.assertEqual(e.exception.status_code, 401)
            async with self.server.connect() as ws:
                self.assertEqual(ws.subprotocol, "affmap.v1")
                hello = json.loads(await ws.recv())
                self.assertEqual(hello["op"], "hello")
                self.assertIn("relevance", hello["streams"])
                self.assertEqual(hello["map_protocol"], 2)
                self.assertIsInstance(hello["runs"], list)
            # The bearer header works too (scripts).
            async with websockets.connect(self.server.ws_url(), extra_headers=self.server.headers(),
                                          open_timeout=10) as ws:
                self.assertEqual(json.loads(await ws.recv())["op"], "hello")
        run_async(go())

    def test_websocket_from_another_site_is_refused(self):
        async def go():
            with self.assertRaises(websockets.exceptions.InvalidStatusCode) as e:
                async with self.server.connect(origin="http://evil.example"):
                    pass
            self.assertEqual(e.exception.status_code, 403)
        run_async(go())


class StaticFilesTest(ServerTest):
    def test_files_with_types_and_etags(self):
        s = self.server
        r = requests.get(s.url + "/", timeout=10)
        self.assertEqual(r.status_code, 200)
        self.assertTrue(r.headers["Content-Type"].startswith("text/html"))
        r = requests.get(s.url + "/js/app.js", timeout=10)
        self.assertEqual(r.status_code, 200)
        self.assertTrue(r.headers["Content-Type"].startswith("text/javascript"))
        self.assertEqual(r.headers["X-Content-Type-Options"], "nosniff")
        etag = r.headers["ETag"]
        again = requests.get(s.url + "/js/app.js", headers={"If-None-Match": etag}, timeout=10)
        self.assertEqual(again.status_code, 304)
        self.assertEqual(requests.get(s.url + "/missing.js", timeout=10).status_code, 404)
        self.assertEqual(requests.post(s.url + "/index.html", timeout=10).status_code, 405)

    def test_nothing_outside_the_web_root(self):
        def status(path):
            c = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=10)
            c.request("GET", path)
            r = c.getresponse()
            body = r.read()
            c.close()
            self.assertNotIn(b"root:", body)
            self.assertNotIn(b"outside the web root", body)
            return r.status
        for path in ["/../../../../etc/passwd", "/js/../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
                     "/js/%2E%2E/%2E%2E/etc/passwd", "/..%2f..%2fetc%2fpasswd", "/leak.txt",
                     "/js/..%5c..%5cetc%5cpasswd", "//etc/passwd"]:
            self.assertIn(status(path), (400, 404), path)
        self.assertEqual(status("/%zz"), 400)
        self.assertEqual(status("/a%00b"), 400)


class BadInputTest(ServerTest):
    def test_malformed_and_wrong_bodies_name_the_field(self):
        s = self.server
        r = s.post("/api/runs", "{not json")
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["error"], "malformed JSON")
        r = s.post("/api/runs", [1, 2])
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["detail"]["field"], "body")
        r = s.post("/api/runs", {"preset": "push", "tags": ["a", 3]})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["detail"]["field"], "tags[1]")
        r = s.post("/api/runs", {"preset": "push", "colour": "red"})
        self.assertEqual(r.json()["detail"]["field"], "colour")
        self.assertIn("unknown field", r.json()["detail"]["message"])
        r = s.post("/api/runs", {"preset": "nope"})
        self.assertEqual(r.json()["detail"]["field"], "preset")
        self.assertIn("push", r.json()["detail"]["message"])
        r = s.post("/api/runs", {"preset": "push", "config": {"classifier": {"alpha": 2}}})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["detail"]["field"], "config")
        self.assertIn("alpha", r.json()["detail"]["message"])
        r = s.post("/api/runs", {"preset": "push", "config": {"iterations": "many"}})
        self.assertEqual(r.status_code, 400)
        self.assertIn("iterations", r.json()["detail"]["message"])
        r = s.post("/api/runs", {"preset": "lift"})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["detail"]["field"], "config.requirements.push")
        r = s.patch("/api/runs/1", {"tags": "x"})
        self.assertIn(r.status_code, (400, 404))
        # Nothing half-made: no run was created by any of these.
        self.assertEqual([x for x in s.get("/api/runs").json()["runs"] if x["name"] == "colour"], [])

    def test_unknown_paths_runs_and_methods(self):
        s = self.server
        self.assertEqual(s.get("/api/runs/99999").status_code, 404)
        self.assertEqual(s.get("/api/runs/abc").status_code, 404)
        self.assertEqual(s.get("/api/nothing").status_code, 404)
        self.assertEqual(s.post("/api/runs/99999/start").status_code, 404)
        r = requests.delete(s.url + "/api/presets", headers=s.headers(), timeout=10)
        self.assertEqual(r.status_code, 405)
        self.assertEqual(s.get("/api/runs/1/metrics?from=x").status_code in (400, 404), True)

    def test_wrong_state_is_a_conflict(self):
        s = self.server
        run = self.create(iterations=2)
        for command in ("pause", "resume", "stop"):
            r = s.post("/api/runs/%d/%s" % (run["id"], command))
            self.assertEqual(r.status_code, 409, command + ": " + r.text)
        self.assertEqual(s.post("/api/runs/%d/label" % run["id"], {"label": "effect"}).status_code, 409)
        self.assertEqual(s.post("/api/runs/%d/start" % run["id"]).status_code, 200)
        s.wait_for(run["id"], lambda r: r["status"] == "finished", what="finished")
        r = s.post("/api/runs/%d/pause" % run["id"])
        self.assertEqual(r.status_code, 409)
        self.assertIn("finished", r.json()["detail"])
        self.assertEqual(s.post("/api/runs/%d/resume" % run["id"]).status_code, 409)
        self.assertEqual(s.post("/api/runs/%d/start" % run["id"]).status_code, 409)
        r = s.post("/api/runs/%d/samples/1/label" % run["id"], {"label": "maybe"})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["detail"]["field"], "label")
        self.assertEqual(s.post("/api/runs/%d/samples/999/label" % run["id"], {"label": "effect"}).status_code, 404)

    def test_huge_body_is_413_and_the_server_keeps_serving(self):
        s = self.server
        r = s.post("/api/runs", "x" * (2 << 20))
        self.assertEqual(r.status_code, 413)
        self.assertEqual(s.get("/api/health").status_code, 200)

    def test_garbage_on_the_socket(self):
        s = self.server
        reply = s.raw(b"\x00\x01\x02garbage\r\n\r\n")
        self.assertTrue(reply.startswith(b"HTTP/1.1 400"), reply[:100])
        reply = s.raw(os.urandom(4096))
        self.assertTrue(reply == b"" or reply.startswith(b"HTTP/1.1 4"), reply[:100])
        self.assertEqual(s.get("/api/health").status_code, 200)

    def test_websocket_bad_messages(self):
        async def go():
            async with self.server.connect() as ws:
                await ws.recv()  # hello
                await ws.send("{not json")
                m = json.loads(await ws.recv())
                self.assertEqual((m["op"], m["error"]), ("error", "malformed JSON"))
                await ws.send(json.dumps({"op": "subscribe", "run": 1, "streams": ["colour"]}))
                m = json.loads(await ws.recv())
                self.assertEqual(m["detail"]["field"], "streams[0]")
                await ws.send(json.dumps({"op": "fly"}))
                m = json.loads(await ws.recv())
                self.assertEqual(m["detail"]["field"], "op")
                await ws.send(json.dumps({"op": "subscribe", "run": 987654, "streams": ["state"]}))
                m = json.loads(await ws.recv())
                self.assertEqual(m["error"], "not found")
                await ws.send(json.dumps({"op": "ping", "id": 5}))
                self.assertEqual(json.loads(await ws.recv()), {"op": "pong", "id": 5})
            async with self.server.connect() as ws:
                await ws.recv()
                await ws.send("x" * (200 * 1024))
                with self.assertRaises(websockets.exceptions.ConnectionClosed) as e:
                    await asyncio.wait_for(ws.recv(), 10)
                self.assertEqual(e.exception.code, 1009)
            async with self.server.connect() as ws:
                await ws.recv()
                await ws.send(b"\x00\x01binary")
                with self.assertRaises(websockets.exceptions.ConnectionClosed) as e:
                    await asyncio.wait_for(ws.recv(), 10)
                self.assertEqual(e.exception.code, 1003)
        run_async(go())
        self.assertEqual(self.server.get("/api/health").status_code, 200)

    def test_configs_name_files_only_under_the_data_roots(self):
        # By default clients may name files under configs/ and the store's
        # folder; anything else is a 400 naming the field, and is not read.
        def create(robot):
            return self.server.post("/api/runs", {"preset": "push", "config": {"iterations": 5, "robot": robot}})
        for robot, field in (({"sim": {"scene": "/etc/passwd"}}, "config.robot.sim.scene"),
                             ({"sim": {"scene": os.path.join(self.server.dir, "..", "x.json")}},
                              "config.robot.sim.scene"),
                             ({"replay": {"dir": "/"}}, "config.robot.replay.dir")):
            r = create(robot)
            self.assertEqual(r.status_code, 400, r.text)
            self.assertEqual(r.json()["detail"]["field"], field, r.text)
            self.assertIn("--data DIR", r.json()["detail"]["message"])
        kitchen = os.path.join(SOURCE, "configs", "scenes", "kitchen.json")
        mine = os.path.join(self.server.dir, "scenes", "mine.json")
        os.makedirs(os.path.dirname(mine), exist_ok=True)
        with open(kitchen) as f, open(mine, "w") as g:
            g.write(f.read())
        for scene in ("kitchen", kitchen, mine):
            r = create({"sim": {"scene": scene}})
            self.assertEqual(r.status_code, 201, r.text)
        stored = self.server.get("/api/runs/%d" % r.json()["id"]).json()["config"]
        self.assertEqual(stored["robot"]["sim"]["scene"], os.path.realpath(mine))
        # --data replaces the defaults: the store's folder is no longer one.
        other = temporary_dir("affmap-data-")
        server = Server(AFFMAP, extra=["--data", other]).start()
        try:
            elsewhere = os.path.join(other, "elsewhere.json")
            with open(kitchen) as f, open(elsewhere, "w") as g:
                g.write(f.read())
            r = server.post("/api/runs", {"preset": "push", "config": {"robot": {"sim": {"scene": elsewhere}}}})
            self.assertEqual(r.status_code, 201, r.text)
            inside_store_folder = os.path.join(server.dir, "mine.json")
            with open(kitchen) as f, open(inside_store_folder, "w") as g:
                g.write(f.read())
            r = server.post("/api/runs", {"preset": "push",
                                          "config": {"robot": {"sim": {"scene": inside_store_folder}}}})
            self.assertEqual(r.status_code, 400, r.text)
        finally:
            server.stop()


class RunLifecycleTest(ServerTest):
    def test_create_start_watch_pause_relabel_resume_stop(self):
        s = self.server
        run = self.create(iterations=300)
        rid = run["id"]
        self.assertEqual(run["status"], "created")
        self.assertEqual(run["affordance"], "push")
        self.assertEqual(s.run(rid)["affordances"], [{"name": "push", "colour": "#e6194b"}])

        async def watch():
            async with s.connect() as ws:
                hello = json.loads(await ws.recv())
                self.assertIn(rid, [r["id"] for r in hello["runs"]])
                await ws.send(json.dumps({"op": "subscribe", "run": rid, "max_points": 5000,
                                          "streams": ["state", "metrics", "events", "relevance", "scene"]}))
                seen = await receive_until(ws, lambda m: isinstance(m, dict) and m["op"] == "subscribed")
                r = s.post("/api/runs/%d/start" % rid)
                self.assertEqual(r.status_code, 200, r.text)
                self.assertEqual(r.json()["status"], "running")
                got = {"metrics": 0, "map": 0, "state": 0, "events": 0}
                maps = []

                def enough(m):
                    if isinstance(m, bytes):
                        got["map"] += 1
                        maps.append(parse_map(m))
                    elif m["op"] in got:
                        got[m["op"]] += 1
                    return got["metrics"] >= 3 and got["map"] >= 6 and got["state"] >= 2
                seen += await receive_until(ws, enough, timeout=120)
                return seen, maps
        seen, maps = run_async(watch())
        scenes = {}
        for f in maps:
            self.assertEqual(f["run"], rid)
            if f["kind"] == "scene":
                # The geometry, once per observed cloud, before the values that refer to it.
                self.assertEqual(f["header"], 80)
                self.assertNotIn(f["scene"], scenes)
                scenes[f["scene"]] = f
                self.assertLessEqual(f["n"], 5000)
                self.assertGreater(f["n"], 1000)
                self.assertGreater(f["total"], f["n"])
                self.assertEqual(f["flags"] & 1, 1)
                self.assertEqual(f["stride"], -(-f["total"] // 5000))
                self.assertEqual(f["flags"] & 6, 6)  # 16-bit supervoxel ids, pixels as a bitmap
                self.assertEqual(f["size"], f["expected_size"])
                zs = f["positions"][2::3]
                self.assertTrue(all(0.3 < z < 1.5 for z in zs))
                self.assertEqual(len(f["pixels"]), f["n"])
                self.assertTrue(all(p < f["width"] * f["height"] for p in f["pixels"]))
            else:
                self.assertEqual(f["kind"], "values")
                self.assertEqual(f["header"], 64)
                self.assertEqual(f["flags"], 0)  # the simulator streams no views: no live map
                self.assertIn(f["stream"], (1, 2))
                self.assertIn(f["scene"], scenes)  # its scene came first
                segments = [x for x in scenes[f["scene"]]["segments"] if x != 0xFFFFFFFF]
                if f["stream"] == 2:
                    self.assertEqual(f["n"], max(segments) + 1)
                    self.assertEqual(f["size"], 64 + 8 * f["n"])
                    self.assertTrue(all(0 <= v <= 1 for v in f["values"]))
                else:
                    self.assertEqual(f["n"], 0)  # the scene's own frame: target only
        # Two captures per iteration (choice, learning) share a scene: fewer scenes than values.
        values = [f for f in maps if f["kind"] == "values" and f["stream"] == 2]
        self.assertGreater(len(values), len(scenes))
        self.assertEqual([f["sequence"] for f in values], sorted(f["sequence"] for f in values))
        metrics = [m for m in seen if isinstance(m, dict) and m["op"] == "metrics"]
        iterations = [row["iteration"] for m in metrics for row in m["rows"]]
        self.assertEqual(iterations, sorted(set(iterations)))  # in order, none twice
        self.assertIn("balanced_accuracy", metrics[0]["rows"][0])

        r = s.post("/api/runs/%d/pause" % rid, {"who": "ana", "reason": "check the scene"})
        self.assertEqual(r.status_code, 202, r.text)
        paused = s.wait_for(rid, lambda r: r["status"] == "paused", what="paused")
        self.assertIsNone(paused["pending"])
        time.sleep(1.5)
        still = s.run(rid)
        self.assertEqual(still["iteration"], paused["iteration"])  # it stopped after the iteration
        with self.db() as db:
            count, = db.execute("SELECT count(*) FROM iterations WHERE run_id = ?", (rid,)).fetchone()
            status, = db.execute("SELECT status FROM runs WHERE id = ?", (rid,)).fetchone()
        self.assertEqual((count, status), (paused["iteration"], "paused"))

        samples = s.get("/api/runs/%d/samples?limit=500" % rid).json()["samples"]
        self.assertEqual(len(samples), paused["iteration"])  # every push executed was learnt
        first = samples[0]
        new_label = "no_effect" if first["label"] == "effect" else "effect"
        r = s.post("/api/runs/%d/samples/%d/label" % (rid, first["iteration"]),
                   {"label": new_label, "who": "ana", "reason": "seen on the camera"})
        self.assertEqual(r.status_code, 200, r.text)
        self.assertEqual(r.json()["sample"]["label"], new_label)
        self.assertEqual(r.json()["sample"]["source"], "operator")
        self.assertTrue(r.json()["sample"]["corrected"])
        self.assertEqual(r.json()["sample"]["target"], first["target"])
        r = s.post("/api/runs/%d/samples/%d/label" % (rid, first["iteration"]), {"label": new_label})
        self.assertEqual(r.status_code, 409)
        again = s.get("/api/runs/%d/samples?from=%d&limit=1" % (rid, first["iteration"])).json()["samples"][0]
        self.assertTrue(again["corrected"])
        self.assertEqual(again["label"], new_label)
        with self.db() as db:
            who, old, new = db.execute("SELECT who, old_label, new_label FROM labels WHERE run_id = ?",
                                       (rid,)).fetchone()
        self.assertEqual(who, "operator:ana")
        self.assertNotEqual(old, new)

        self.assertEqual(s.patch("/api/runs/%d" % rid, {"tags": ["rep1", "kitchen"], "notes": "n1",
                                                        "name": "lifecycle"}).status_code, 200)
        r = s.post("/api/runs/%d/resume" % rid)
        self.assertEqual(r.status_code, 200, r.text)
        self.assertEqual(r.json()["status"], "running")
        s.wait_for(rid, lambda r: r["iteration"] >= paused["iteration"] + 2, what="two more iterations")
        r = s.post("/api/runs/%d/stop" % rid, {"who": "ana"})
        self.assertEqual(r.status_code, 202)
        self.assertEqual(r.json()["pending"], "stop")
        stopped = s.wait_for(rid, lambda r: r["status"] == "stopped", what="stopped")
        self.assertTrue(stopped["resumable"])
        self.assertEqual(stopped["tags"], ["rep1", "kitchen"])
        self.assertEqual(stopped["name"], "lifecycle")

        # The store holds what the API said.
        with self.db() as db:
            status, name, notes = db.execute("SELECT status, name, notes FROM runs WHERE id = ?", (rid,)).fetchone()
            count, = db.execute("SELECT count(*) FROM iterations WHERE run_id = ?", (rid,)).fetchone()
            kinds = [k for k, in db.execute("SELECT kind FROM events WHERE run_id = ? ORDER BY id", (rid,))]
        self.assertEqual((status, name, notes), ("stopped", "lifecycle", "n1"))
        self.assertEqual(count, stopped["iteration"])
        for kind in ("created", "started", "command", "status", "relabel", "annotated", "renamed"):
            self.assertIn(kind, kinds)
        events = s.get("/api/runs/%d/events" % rid).json()["events"]
        self.assertEqual(len(events), len(kinds))
        commands = [e["detail"].get("command") for e in events if e["kind"] == "command"]
        self.assertEqual([c for c in commands if c in ("pause", "stop")], ["pause", "stop"])
        rows = s.get("/api/runs/%d/metrics" % rid).json()["rows"]
        self.assertEqual([r["iteration"] for r in rows], list(range(1, stopped["iteration"] + 1)))
        exported = s.get("/api/runs/%d/export?format=json" % rid).json()
        self.assertEqual(len(exported["samples"]), stopped["iteration"])
        csv = s.get("/api/runs/%d/export?format=csv" % rid)
        self.assertTrue(csv.headers["Content-Type"].startswith("text/csv"))
        self.assertEqual(len(csv.text.strip().splitlines()), stopped["iteration"] + 1)
        m = s.get("/api/runs/%d/map/scene?format=json&max_points=100" % rid).json()
        self.assertLessEqual(len(m["points"]), 100)
        self.assertGreater(len(m["points"]), 50)
        a = s.get("/api/runs/%d/map/affordances?format=json" % rid).json()
        self.assertEqual(a["stream"], "affordances")
        self.assertEqual(a["scene"], m["scene"])
        # Every point's supervoxel has its value (the 100 points show some of them).
        self.assertGreater(len(a["supervoxels"]), max(p[6] for p in m["points"] if p[6] is not None))
        b = s.get("/api/runs/%d/map/choice?max_points=2000" % rid)
        self.assertEqual(b.headers["Content-Type"], "application/octet-stream")
        choice = parse_map(b.content)
        self.assertEqual((choice["kind"], choice["stream"]), ("values", 3))
        self.assertAlmostEqual(sum(choice["values"]), 1.0, places=3)
        g = parse_map(s.get("/api/runs/%d/map/scene?max_points=2000" % rid).content)
        self.assertEqual((g["kind"], g["scene"]), ("scene", choice["scene"]))
        self.assertLessEqual(g["n"], 2000)

    def test_map_window_holds_maps_until_acknowledged(self):
        s = self.server
        run = self.create(iterations=8)

        async def go():
            async with s.connect() as ws:
                await ws.recv()
                await ws.send(json.dumps({"op": "subscribe", "run": run["id"], "streams": ["metrics", "relevance"],
                                          "max_points": 1000, "map_window": 1}))
                self.assertEqual(s.post("/api/runs/%d/start" % run["id"]).status_code, 200)
                maps, rows = [], []

                def three_iterations(m):
                    if isinstance(m, bytes):
                        maps.append(parse_map(m))
                    elif m["op"] == "metrics":
                        rows.extend(m["rows"])
                    return len(rows) >= 3
                await receive_until(ws, three_iterations, timeout=120)
                self.assertEqual(len(maps), 1)  # nothing more until it is acknowledged
                self.assertEqual(maps[0]["kind"], "scene")  # the geometry goes first
                await ws.send(json.dumps({"op": "ack"}))
                seen = await receive_until(ws, lambda m: isinstance(m, bytes), timeout=60)
                newest = parse_map(seen[-1])
                # The next map is a recent one: those in between were skipped
                # (a newer scene, then values that refer to it).
                self.assertGreaterEqual(newest["iteration"], maps[0]["iteration"] + 2)
                if newest["kind"] == "scene":
                    await ws.send(json.dumps({"op": "ack"}))
                    seen = await receive_until(ws, lambda m: isinstance(m, bytes), timeout=60)
                    values = parse_map(seen[-1])
                    self.assertEqual((values["kind"], values["scene"]), ("values", newest["scene"]))
        run_async(go())

    def test_a_paced_simulator_run_shows_its_motions_live(self):
        # Paced, the simulator takes (half) its motions' time and its camera
        # streams them; the live map scores them between the iterations' maps.
        # (metrics_every past the run's end: no truth to wait for, which on
        # the kitchen's first frame takes seconds; the run is stopped before.)
        s = self.server
        run = self.create(iterations=1000, start=True, metrics_every=100000,
                          robot={"sim": {"options": {"pacing": 0.5}}})
        frames, live = live_maps(s, run["id"], lambda live: len(live) >= 3, window=3)
        self.assertEqual(s.post("/api/runs/%d/stop" % run["id"]).status_code, 202)
        self.assertGreaterEqual(len(live), 3, "live maps of a paced simulator run: %d of %d" % (len(live), len(frames)))
        # One numbering with the iterations' maps (a new subscription's first
        # map is the newest, so the subscriptions' frames stay in order too).
        captures = [f["sequence"] for f in frames]
        self.assertEqual(captures, sorted(captures))
        s.wait_for(run["id"], lambda x: x["status"] == "stopped", what="stopped")

    def test_several_runs_at_once_each_in_its_own_world(self):
        s = self.server
        runs = [self.create(iterations=4, start=True, seed=seed) for seed in (11, 12)]
        self.assertTrue(all(r["live"] for r in runs))
        done = [s.wait_for(r["id"], lambda x: x["status"] == "finished", what="finished") for r in runs]
        self.assertEqual([d["iteration"] for d in done], [4, 4])
        targets = [[x["target"] for x in s.get("/api/runs/%d/samples" % r["id"]).json()["samples"]] for r in runs]
        self.assertNotEqual(targets[0], targets[1])  # different seeds, independent worlds

    def test_a_run_that_throws_fails_and_the_server_stays_up(self):
        s = self.server
        # A workspace far from the table: no supervoxel to act on, scene after scene.
        run = self.create(iterations=5, start=True,
                          perception={"workspace": {"min": [5, 5, 5], "max": [5.1, 5.1, 5.1]}})
        failed = s.wait_for(run["id"], lambda r: r["status"] == "failed", what="failed")
        self.assertTrue(failed["status_reason"])
        self.assertTrue(failed["resumable"])
        self.assertFalse(failed["live"])
        self.assertEqual(s.get("/api/health").status_code, 200)
        kinds = [e["kind"] for e in s.get("/api/runs/%d/events" % run["id"]).json()["events"]]
        self.assertEqual(kinds[-1], "status")

    def test_reconnecting_client_gets_state_metrics_and_map_at_once(self):
        s = self.server
        run = self.create(iterations=3, start=True)
        s.wait_for(run["id"], lambda r: r["status"] == "finished", what="finished")

        async def go():
            async with s.connect() as ws:
                await ws.recv()
                await ws.send(json.dumps({"op": "subscribe", "run": run["id"], "metrics_from": 2,
                                          "streams": ["state", "metrics", "affordances"], "max_points": 1000}))
                got = {}

                def done(m):
                    key = ("scene" if m[:4] == b"AFS2" else "map") if isinstance(m, bytes) else m["op"]
                    got[key] = m
                    return all(k in got for k in ("state", "metrics", "scene", "map"))
                await receive_until(ws, done, timeout=20)
                return got
        got = run_async(go())
        self.assertEqual(got["state"]["state"]["status"], "finished")
        self.assertEqual([r["iteration"] for r in got["metrics"]["rows"]], [2, 3])
        self.assertEqual(parse_map(got["map"])["stream"], 4)
        self.assertEqual(parse_map(got["map"])["kind"], "values")
        self.assertEqual(parse_map(got["scene"])["scene"], parse_map(got["map"])["scene"])

    def test_documented_endpoints_answer(self):
        """Every endpoint docs/api.md lists exists (no 404 "no API path", no 405)."""
        s = self.server
        run = self.create(iterations=1, start=True)
        s.wait_for(run["id"], lambda r: r["status"] == "finished", what="finished")
        with open(os.path.join(SOURCE, "docs", "api.md")) as f:
            doc = f.read()
        headings = re.findall(r"^#### `(GET|POST|PATCH|DELETE) (/api/[^`?]*)", doc, re.M)
        self.assertGreater(len(headings), 12)
        for method, path in headings:
            for variant in re.findall(r"\{([a-z|]+)\}", path):
                if "|" in variant:
                    path = path.replace("{%s}" % variant, variant.split("|")[0])
            path = re.sub(r"([a-z]+)(\|[a-z]+)+$", r"\1", path)  # start|pause|...: the first
            path = path.replace("{id}", str(run["id"])).replace("{iteration}", "1")
            r = requests.request(method, s.url + path, headers=s.headers(), timeout=30,
                                 data=json.dumps({"label": "effect"}) if method == "POST" else None)
            self.assertNotEqual(r.status_code, 405, (method, path, r.text))
            if r.status_code == 404:
                self.assertNotIn("no API path", r.text, (method, path))


class OperatorLabelTest(ServerTest):
    extra = ("--label-timeout", "3")

    def test_operator_answers_each_action(self):
        s = self.server
        run = self.create(iterations=3, affordance={"detector": "operator"})
        rid = run["id"]

        async def go():
            async with s.connect() as ws:
                await ws.recv()
                await ws.send(json.dumps({"op": "subscribe", "run": rid, "streams": ["state"]}))
                await receive_until(ws, lambda m: isinstance(m, dict) and m["op"] == "subscribed")
                self.assertEqual(s.post("/api/runs/%d/start" % rid).status_code, 200)
                answers = ["effect", "no_effect", "effect"]
                for answer in answers:
                    seen = await receive_until(ws, lambda m: isinstance(m, dict) and m["op"] == "awaiting_label",
                                               timeout=60)
                    prompt = seen[-1]
                    self.assertEqual(prompt["run"], rid)
                    self.assertIn("target", prompt["action"])
                    state = s.run(rid)
                    self.assertEqual(state["status"], "awaiting_label")
                    self.assertEqual(state["awaiting"]["iteration"], prompt["iteration"])
                    self.assertEqual(state["awaiting"]["action"]["target"], prompt["action"]["target"])
                    r = s.post("/api/runs/%d/label" % rid, {"label": answer, "who": "bo"})
                    self.assertEqual(r.status_code, 200, r.text)
                    self.assertNotEqual(r.json()["status"], "awaiting_label")
                return answers
        answers = run_async(go())
        done = s.wait_for(rid, lambda r: r["status"] == "finished", what="finished")
        self.assertEqual(done["samples"], {"effect": 2, "no_effect": 1})
        samples = s.get("/api/runs/%d/samples" % rid).json()["samples"]
        self.assertEqual([x["label"] for x in samples], answers)
        self.assertTrue(all(x["source"] == "operator" for x in samples))
        with self.db() as db:
            stored = db.execute("SELECT label, label_source FROM samples WHERE run_id = ? ORDER BY iteration",
                                (rid,)).fetchall()
            who = [json.loads(d)["label"] for d, in db.execute(
                "SELECT detail FROM events WHERE run_id = ? AND kind = 'command' ORDER BY id", (rid,))
                if json.loads(d).get("command") == "label"]
        self.assertEqual([src for _, src in stored], ["operator"] * 3)
        self.assertEqual([lab for lab, _ in stored], [1, 0, 1])
        self.assertEqual(who, answers)
        self.assertEqual(s.post("/api/runs/%d/label" % rid, {"label": "effect"}).status_code, 409)

    def test_no_answer_pauses_after_the_timeout(self):
        s = self.server
        run = self.create(iterations=2, start=True, affordance={"detector": "operator"})
        paused = s.wait_for(run["id"], lambda r: r["status"] == "paused", timeout=60, what="paused by the timeout")
        self.assertIn("no operator label", paused["status_reason"])
        self.assertEqual(paused["iteration"], 0)
        self.assertEqual(s.post("/api/runs/%d/resume" % run["id"]).status_code, 200)
        s.wait_for(run["id"], lambda r: r["status"] == "awaiting_label", what="awaiting again")
        self.assertEqual(s.post("/api/runs/%d/label" % run["id"], {"label": "no_effect"}).status_code, 200)
        self.assertEqual(s.run(run["id"])["iteration"], 1)
        self.assertEqual(s.post("/api/runs/%d/stop" % run["id"]).status_code, 202)
        s.wait_for(run["id"], lambda r: r["status"] == "stopped", what="stopped")


class RestartTest(unittest.TestCase):
    def test_sigkill_mid_run_then_resume(self):
        server = Server(AFFMAP).start()
        try:
            r = server.post("/api/runs", {"preset": "push", "config": {"iterations": 200}, "start": True})
            self.assertEqual(r.status_code, 201, r.text)
            rid = r.json()["id"]
            before = server.wait_for(rid, lambda r: r["iteration"] >= 3, what="3 iterations")["iteration"]
        finally:
            server.kill()
        again = Server(AFFMAP, db=server.db, token=server.token).start()
        try:
            run = again.run(rid)
            self.assertEqual(run["status"], "interrupted")
            self.assertTrue(run["resumable"])
            self.assertFalse(run["live"])
            self.assertGreaterEqual(run["iteration"], before)
            # Its map, rebuilt from the last stored scene and classifier.
            m = again.get("/api/runs/%d/map/scene?format=json&max_points=500" % rid)
            self.assertEqual(m.status_code, 200, m.text)
            self.assertGreater(len(m.json()["points"]), 100)
            v = again.get("/api/runs/%d/map/relevance?format=json" % rid)
            self.assertEqual(v.json()["scene"], m.json()["scene"])
            self.assertGreater(len(v.json()["supervoxels"]), 10)
            self.assertGreaterEqual(m.json()["iteration"], 1)
            self.assertLessEqual(m.json()["iteration"], run["iteration"])
            r = again.post("/api/runs/%d/resume" % rid)
            self.assertEqual(r.status_code, 200, r.text)
            after = again.wait_for(rid, lambda r: r["iteration"] >= run["iteration"] + 2, what="progress")
            self.assertEqual(after["status"], "running")
            self.assertEqual(again.post("/api/runs/%d/stop" % rid).status_code, 202)
            stopped = again.wait_for(rid, lambda r: r["status"] == "stopped", what="stopped")
            rows = again.get("/api/runs/%d/metrics" % rid).json()["rows"]
            self.assertEqual([x["iteration"] for x in rows], list(range(1, stopped["iteration"] + 1)))
            events = again.get("/api/runs/%d/events" % rid).json()["events"]
            self.assertIn("resumed", [e["kind"] for e in events])
        finally:
            again.stop()

    def test_a_killed_unreaped_owner_leaves_its_runs_resumable(self):
        # Server A drives a run; server B on the same store sees it running
        # and may not take it. A is killed and left a zombie (never waited
        # for): B's resume finds the owner gone, and so does a server C
        # opened meanwhile.
        first = Server(AFFMAP).start()
        second = third = sweeper = None
        try:
            r = first.post("/api/runs", {"preset": "push", "config": {"iterations": 200}, "start": True})
            self.assertEqual(r.status_code, 201, r.text)
            rid = r.json()["id"]
            first.wait_for(rid, lambda r: r["iteration"] >= 2, what="2 iterations")
            # B checks owners only when it lists or resumes; D every second.
            second = Server(AFFMAP, db=first.db, token=first.token, extra=["--owner-check", "0"]).start()
            sweeper = Server(AFFMAP, db=first.db, token=first.token, extra=["--owner-check", "1"]).start()
            self.assertEqual(second.run(rid)["status"], "running")
            r = second.post("/api/runs/%d/resume" % rid)
            self.assertEqual(r.status_code, 409, r.text)  # its owner lives
            pid = first.process.pid
            os.kill(pid, signal.SIGKILL)
            deadline = time.time() + 10
            while time.time() < deadline:  # a zombie: killed, not reaped
                with open("/proc/%d/stat" % pid) as f:
                    if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                        break
                time.sleep(0.05)
            else:
                self.fail("server A did not become a zombie")
            # D's sweep sees the owner gone without being asked.
            sweeper.wait_for(rid, lambda r: r["status"] == "interrupted", timeout=20, what="interrupted by the sweep")
            third = Server(AFFMAP, db=first.db, token=first.token).start()
            self.assertEqual(third.run(rid)["status"], "interrupted")
            third.stop()
            third = None
            # B still holds what it read at its start, until it lists or is
            # asked to act on the run: a refusal then names what the run is.
            self.assertEqual(second.run(rid)["status"], "running")
            r = second.post("/api/runs/%d/pause" % rid)
            self.assertEqual(r.status_code, 409, r.text)
            self.assertIn("is interrupted", r.text)
            self.assertEqual(second.run(rid)["status"], "interrupted")
            listed = {r["id"]: r for r in second.get("/api/runs").json()["runs"]}
            self.assertEqual(listed[rid]["status"], "interrupted")
            r = second.post("/api/runs/%d/resume" % rid)
            self.assertEqual(r.status_code, 200, r.text)
            resumed = second.wait_for(rid, lambda r: r["live"] and r["status"] == "running", what="resumed")
            self.assertGreaterEqual(resumed["iteration"], 2)
            self.assertEqual(second.post("/api/runs/%d/stop" % rid).status_code, 202)
            second.wait_for(rid, lambda r: r["status"] == "stopped", what="stopped")
        finally:
            first.kill()  # reaps it
            for s in (second, third, sweeper):
                if s:
                    s.stop()


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--affmap", required=True)
    args, rest = parser.parse_known_args()
    AFFMAP = os.path.abspath(args.affmap)
    passed = unittest.main(argv=[sys.argv[0]] + rest, verbosity=2, exit=False).result.wasSuccessful()
    remove_temporary(keep=not passed)  # the servers' logs and databases, when a test failed
    sys.exit(0 if passed else 1)
