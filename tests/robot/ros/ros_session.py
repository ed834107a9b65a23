"""A ROS master on a free port with ROS_HOME/ROS_LOG_DIR in a temporary
folder, and child processes started in its environment, all stopped on exit."""
import os
import socket
import subprocess
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RosSession:
    def __enter__(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="affmap-ros-")
        self.dir = self._tmp.name
        port = free_port()
        self.env = dict(os.environ)
        self.env.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
                        ROS_HOME=self.dir, ROS_LOG_DIR=os.path.join(self.dir, "log"))
        self.env.pop("ROS_HOSTNAME", None)
        self.children = []
        self.start(["/usr/bin/rosmaster", "--core", "-p", str(port)], "master.log")
        deadline = time.monotonic() + 20
        while subprocess.run(["rosnode", "list"], env=self.env, capture_output=True).returncode != 0:
            if time.monotonic() > deadline:
                raise SystemExit("rosmaster did not answer")
            time.sleep(0.1)
        return self

    def start(self, argv, log):
        out = open(os.path.join(self.dir, log), "w")
        child = subprocess.Popen(argv, env=self.env, stdout=out, stderr=subprocess.STDOUT)
        self.children.append(child)
        return child

    def run(self, argv, timeout=240):
        return subprocess.run(argv, env=self.env, capture_output=True, text=True, timeout=timeout)

    def __exit__(self, *exc):
        for child in reversed(self.children):
            if child.poll() is None:
                child.terminate()
                try:
                    child.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()
        self._tmp.cleanup()
        return False
