"""A ROS master on a free port with ROS_HOME/ROS_LOG_DIR in a temporary
folder, and child processes started in its environment, all stopped on exit;
the folder is removed then, or kept (and named) when the session ends in an
exception, for the master's and nodes' logs."""
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RosSession:
    def __enter__(self):
        self.dir = tempfile.mkdtemp(prefix="affmap-ros-")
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
                self.__exit__(SystemExit, None, None)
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

    def __exit__(self, failure, *_):
        for child in reversed(self.children):
            if child.poll() is None:
                child.terminate()
                try:
                    child.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()
        if failure:
            print("kept %s" % self.dir, file=sys.stderr)
        else:
            shutil.rmtree(self.dir, ignore_errors=True)
        return False
