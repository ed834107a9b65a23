"""Starts and stops a real `affmap serve` on loopback for the API tests, and
speaks its HTTP API and WebSocket (docs/api.md)."""

import asyncio
import json
import os
import re
import secrets
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

import requests
import websockets

_temporary = []  # folders of temporary_dir(), removed by remove_temporary()


def temporary_dir(prefix):
    """A fresh folder under the system's temporary folder, for remove_temporary()."""
    path = tempfile.mkdtemp(prefix=prefix)
    _temporary.append(path)
    return path


def remove_temporary(keep=False):
    """Removes the folders of temporary_dir(); with keep (a test failed), leaves
    them and prints where they are, for the server logs and databases."""
    for path in _temporary:
        if keep:
            print("kept %s" % path, file=sys.stderr)
        else:
            shutil.rmtree(path, ignore_errors=True)
    _temporary.clear()


class Server:
    """One `affmap serve` process on 127.0.0.1 with its own database and log
    in a temporary_dir() (the database outlives stop(), for a restart)."""

    def __init__(self, affmap, db=None, token=None, web=None, extra=()):
        self.affmap = affmap
        self.dir = temporary_dir("affmap-api-")
        self.db = db or os.path.join(self.dir, "affmap.db")
        self.token = token or secrets.token_hex(12)
        self.web = web
        self.extra = list(extra)
        self.process = None
        self.port = None
        self.stderr_path = os.path.join(self.dir, "server.log")

    def start(self, timeout=20):
        args = [self.affmap, "serve", "--port", "0", "--db", self.db, "--token", self.token]
        if self.web:
            args += ["--web", self.web]
        args += self.extra
        self.stderr = open(self.stderr_path, "ab")
        self.process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self.stderr, text=True)
        deadline = time.time() + timeout
        line = ""
        while time.time() < deadline:
            line = self.process.stdout.readline()
            if line:
                break
            if self.process.poll() is not None:
                raise RuntimeError("affmap serve exited: " + self.log())
        match = re.search(r"http://127\.0\.0\.1:(\d+)/\?token=(\S+)", line)
        if not match:
            raise RuntimeError("no address printed: %r %s" % (line, self.log()))
        self.port = int(match.group(1))
        assert match.group(2) == self.token
        self.url = "http://127.0.0.1:%d" % self.port
        return self

    def log(self):
        try:
            with open(self.stderr_path, "rb") as f:
                return f.read().decode(errors="replace")[-4000:]
        except OSError:
            return ""

    def stop(self, sig=signal.SIGTERM, timeout=30):
        if self.process and self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process and self.process.stdout:
            self.process.stdout.close()
        if getattr(self, "stderr", None):
            self.stderr.close()

    def kill(self):
        self.stop(signal.SIGKILL)

    # ---- HTTP ---------------------------------------------------------------

    def headers(self, token=None):
        return {"Authorization": "Bearer " + (token or self.token)}

    def get(self, path, token=None, **kw):
        return requests.get(self.url + path, headers=self.headers(token), timeout=30, **kw)

    def post(self, path, body=None, token=None, **kw):
        data = json.dumps(body) if body is not None and not isinstance(body, (str, bytes)) else body
        return requests.post(self.url + path, data=data, headers=self.headers(token), timeout=60, **kw)

    def patch(self, path, body):
        return requests.patch(self.url + path, data=json.dumps(body), headers=self.headers(), timeout=30)

    def run(self, run_id):
        r = self.get("/api/runs/%d" % run_id)
        r.raise_for_status()
        return r.json()

    def wait_for(self, run_id, predicate, timeout=120, what="a condition"):
        deadline = time.time() + timeout
        last = None
        while time.time() < deadline:
            last = self.run(run_id)
            if predicate(last):
                return last
            time.sleep(0.1)
        raise AssertionError("run %d: timed out waiting for %s; last state %s\n%s" %
                             (run_id, what, json.dumps(last)[:600], self.log()))

    def raw(self, data, timeout=5):
        """Sends raw bytes on a fresh connection; returns what came back."""
        with socket.create_connection(("127.0.0.1", self.port), timeout=timeout) as s:
            s.sendall(data)
            chunks = []
            try:
                while True:
                    chunk = s.recv(65536)
                    if not chunk:
                        break
                    chunks.append(chunk)
            except socket.timeout:
                pass
            return b"".join(chunks)

    # ---- WebSocket ----------------------------------------------------------

    def ws_url(self):
        return "ws://127.0.0.1:%d/ws" % self.port

    def connect(self, token=None, **kw):
        return websockets.connect(self.ws_url(),
                                  subprotocols=["affmap.v1", "affmap.token." + (token or self.token)],
                                  max_size=64 << 20, open_timeout=10, **kw)


def parse_map(frame):
    """The header and arrays of a binary map frame (docs/api.md, "Map frames"):
    a scene frame (magic AFS2: the points) or a value frame (AFV2: per supervoxel)."""
    magic, stream, flags, header, run, iteration, scene, n, published = struct.unpack_from("<4sBBHqqQII", frame, 0)
    out = {"magic": magic, "stream": stream, "flags": flags, "header": header, "run": run,
           "iteration": iteration, "scene": scene, "n": n, "published_ms": published, "size": len(frame)}
    if magic == b"AFS2":
        total, width, height, stride = struct.unpack_from("<IIII", frame, 40)
        origin = struct.unpack_from("<3f", frame, 56)
        scale = struct.unpack_from("<3f", frame, 68)
        q = struct.unpack_from("<%dH" % (3 * n), frame, header) if n else ()
        narrow, bitmap = flags & 2, flags & 4
        ids = (header + 9 * n + 3) // 4 * 4
        pixels_at = (ids + (2 if narrow else 4) * n + 3) // 4 * 4
        segments = struct.unpack_from("<%d%s" % (n, "H" if narrow else "I"), frame, ids) if n else ()
        if narrow:
            segments = tuple(0xFFFFFFFF if x == 0xFFFF else x for x in segments)
        bits = frame[pixels_at:] if bitmap else b""
        pixels = tuple(8 * b + k for b, byte in enumerate(bits) if byte for k in range(8) if byte >> k & 1)
        out.update({"kind": "scene", "total": total, "width": width, "height": height, "stride": stride,
                    "positions": tuple(origin[i % 3] + v * scale[i % 3] for i, v in enumerate(q)),
                    "colours": frame[header + 6 * n: header + 9 * n], "segments": segments, "pixels": pixels,
                    "expected_size": pixels_at + ((width * height + 7) // 8 if bitmap else 0)})
    elif magic == b"AFV2":
        segment, tx, ty, tz, maxv, sequence = struct.unpack_from("<iffffI", frame, 40)
        out.update({"kind": "values", "target_segment": segment, "target": (tx, ty, tz), "max_value": maxv,
                    "sequence": sequence, "colours": frame[header: header + 4 * n],
                    "values": struct.unpack_from("<%df" % n, frame, header + 4 * n) if n else ()})
    return out


async def map_frames(server, run, seconds, streams=("relevance",), max_points=2000, window=2):
    """The binary map frames a subscriber to `streams` of `run` receives in
    `seconds`, each acknowledged: (monotonic time, Unix ms mod 2^32 received,
    bytes)."""
    frames = []
    async with server.connect() as ws:
        await ws.send(json.dumps({"op": "subscribe", "run": run, "streams": list(streams),
                                  "max_points": max_points, "map_window": window}))
        deadline = time.time() + seconds
        while time.time() < deadline:
            try:
                raw = await asyncio.wait_for(ws.recv(), max(0.01, deadline - time.time()))
            except asyncio.TimeoutError:
                break
            if isinstance(raw, bytes):
                frames.append((time.monotonic(), int(time.time() * 1000) & 0xFFFFFFFF, raw))
                await ws.send(json.dumps({"op": "ack"}))
    return frames


def live_maps(server, run, enough, timeout=90, window=2):
    """The value frames (parsed) a subscriber to `run`'s relevance gets, and
    among them the distinct live captures (flag 1, by sequence), collected in
    6 s subscriptions until enough(live) holds or `timeout` s went by: the
    live map's thread runs at the lowest priority, and on a busy machine it
    may wait long for a core (so never timed). A new subscription gets the
    newest map again: a capture counts once. Returns (frames, live)."""
    frames, live = [], []
    deadline = time.time() + timeout
    while not enough(live) and time.time() < deadline:
        frames += [f for f in (parse_map(raw) for _, _, raw in asyncio.run(map_frames(server, run, 6, window=window)))
                   if f["kind"] == "values"]
        live = list({f["sequence"]: f for f in frames if f["flags"] & 1}.values())
    return frames, live


async def receive_until(ws, predicate, timeout=60):
    """Messages (dicts for text, bytes for binary) until predicate(message) holds."""
    seen = []
    deadline = time.time() + timeout
    while True:
        left = deadline - time.time()
        if left <= 0:
            raise AssertionError("timed out; received %d messages, last %s" %
                                 (len(seen), [m if isinstance(m, dict) else "<%d bytes>" % len(m)
                                              for m in seen[-5:]]))
        raw = await asyncio.wait_for(ws.recv(), left)
        message = json.loads(raw) if isinstance(raw, str) else raw
        seen.append(message)
        if predicate(message):
            return seen
