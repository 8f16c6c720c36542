"""Worker processes forked from one that has already imported them.

A worker started as `python -m framework.grading.worker` pays 0.3-0.5 s of Python start-up and
imports (numpy, moderngl, the framework) before its first shader compiles. A fork server is a
process started once per grading process, the first time it needs a worker, with that worker's
command-line environment and folder: it imports what a worker imports, creates no OpenGL
context (a process must not fork once EGL and llvmpipe run in it), and for each request forks a
child that sets its own CPU and address-space limits, writes its stderr to the request's file,
runs the worker's main with the request's arguments and leaves by os._exit. The server sends the
child's pid at once, with a pidfd of it by which the grader's wall-clock backstop kills exactly
that process, and later its wait status and resource use, so that the grader sees the same exit
as from a process it started itself (runner.WorkerExit).

A server serves one folder and one environment, but for the variables that its imports do not
read (LATE_VARIABLES), which each child sets as its request has them, with the rest, before any
GL library loads: others, such as PYTHONPATH or a BLAS library's thread count, take effect when
Python starts, so a request that differs in one gets a server of its own. The children run
the framework's Python code as it was when their server started, as the grading process runs
its own: one that outlives an edit of that code (atmos grade --watch) forks the old code, which
reads the shaders, specs and submissions afresh. Before its first fork it parses what every worker
reads alike (worker.read_ahead: the specs, presets and shaders, in caches keyed by their content),
so a child parses only what differs. The server is single-threaded; it leaves when
its grading process closes the control socket (or exits), killing any child still running.

    python -m framework.grading.fork_server FD     (FD: the control socket, inherited)
"""
from __future__ import annotations

import atexit
import gc
import json
import os
import re
import resource
import select
import selectors
import signal
import socket
import subprocess
import sys
import threading
import traceback
from dataclasses import dataclass

MODULE = "framework.grading.fork_server"
MAX_MESSAGE_BYTES = 1 << 20
READY = b"ready"
# How long a starting server may take to import the worker's modules before the grader runs its
# workers the slow way (the imports take 0.3-0.5 s on an idle core).
START_SECONDS = 60.0
# How long a server may take to report a worker it forked, or the end of one that has ended.
REPORT_SECONDS = 30.0
# Variables no module a worker imports reads: the course's (the worker has its course from its
# command line, Course.from_json) and the name of the test pytest runs, which differs in every
# test; a request may differ from its server in these.
LATE_VARIABLES = re.compile(r"ATMOS_\w*|PYTEST_CURRENT_TEST")
# Servers kept at once by a grading process: one per environment and folder its workers had.
MAX_SERVERS = 4


class ServerGone(Exception):
    """The fork server could not take a request or died before reporting its child's end."""


# -- the grading process's side ----------------------------------------------------------------

@dataclass
class ForkedWorker:
    """A worker the server forked: its pid, a pidfd of it, and the socket on which its end comes."""
    pid: int
    pidfd: int
    reply: socket.socket
    server: "ForkServer"

    def stop(self) -> bool:
        """SIGKILL to this process (never to another that reused its pid) unless it has ended;
        whether it was still running."""
        if has_exited(self.pidfd):
            return False
        try:
            signal.pidfd_send_signal(self.pidfd, signal.SIGKILL)
        except ProcessLookupError:
            return False          # it ended meanwhile
        return True

    def wait(self) -> tuple[int, float, int]:
        """Its wait status, CPU seconds (user + system) and peak resident bytes, once it has
        ended; raises ServerGone if the server died first or does not report an end within
        REPORT_SECONDS (the worker is then killed)."""
        if self.reply not in select.select([self.reply, self.pidfd], [], [])[0]:
            select.select([self.reply], [], [], REPORT_SECONDS)      # it has ended: the report is due
        try:
            self.reply.setblocking(False)
            message = self.reply.recv(MAX_MESSAGE_BYTES)
        except OSError:
            message = b""
        if not message:
            self.stop()
            select.select([self.pidfd], [], [])          # gone before the caller starts another
            raise ServerGone("the fork server died while its worker ran")
        end = json.loads(message)
        return end["status"], end["cpu_seconds"], end["peak_resident_bytes"]

    def close(self) -> None:
        self.reply.close()
        os.close(self.pidfd)


def has_exited(pidfd: int) -> bool:
    """Whether the process of `pidfd` has ended (a pidfd reads as ready from then on)."""
    return bool(select.select([pidfd], [], [], 0)[0])


class ForkServer:
    """The grading process's handle on one server process."""

    def __init__(self, env: dict[str, str], cwd: str):
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        with theirs:
            self.process = subprocess.Popen([sys.executable, "-m", MODULE, str(theirs.fileno())],
                                            pass_fds=[theirs.fileno()], stdin=subprocess.DEVNULL,
                                            stdout=subprocess.DEVNULL, env=env, cwd=cwd)
        self.control = ours
        self.lock = threading.Lock()
        self.control.settimeout(START_SECONDS)
        try:
            ready = self.control.recv(len(READY))
        except OSError:
            ready = b""
        self.control.settimeout(None)
        if ready != READY:
            self.close()
            raise ServerGone("the fork server did not start")

    def fork(self, arguments: list[str], env: dict[str, str], stderr_fd: int, cpu_limits: tuple[int, int],
             memory_bytes: int) -> ForkedWorker:
        """A worker running `arguments` in `env` under these limits, its stderr written to `stderr_fd`."""
        request = json.dumps({"arguments": arguments, "environment": env, "cpu_limits": cpu_limits,
                              "memory_bytes": memory_bytes})
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            with theirs:
                with self.lock:
                    socket.send_fds(self.control, [request.encode()], [theirs.fileno(), stderr_fd])
            ours.settimeout(REPORT_SECONDS)
            message, fds, _, _ = socket.recv_fds(ours, MAX_MESSAGE_BYTES, 1)
            ours.settimeout(None)
        except OSError as exc:              # a timeout among them
            ours.close()
            raise ServerGone(f"the fork server is gone ({exc})") from None
        started = json.loads(message) if message else {}
        if "pid" not in started or len(fds) != 1:
            ours.close()
            for fd in fds:
                os.close(fd)
            raise ServerGone(started.get("error", "the fork server is gone"))
        return ForkedWorker(started["pid"], fds[0], ours, self)

    def close(self) -> None:
        """Ends the server (it leaves at the control socket's end) and reaps it, so that its
        and its workers' CPU time are counted for this process."""
        self.control.close()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.kill()

    def kill(self) -> None:
        """Ends a server that failed to answer."""
        self.control.close()
        self.process.kill()
        self.process.wait()


class ForkServers:
    """This process's servers, one per environment and folder, started on first use; a
    start that failed is not tried again for them."""

    def __init__(self):
        self.lock = threading.Lock()
        self.servers: dict[tuple, ForkServer | None] = {}
        self.owner = os.getpid()

    def server(self, env: dict[str, str], cwd: str) -> ForkServer | None:
        key = (cwd, tuple(sorted((name, value) for name, value in env.items() if not LATE_VARIABLES.fullmatch(name))))
        with self.lock:
            if os.getpid() != self.owner:           # a forked copy of the grader: not its servers
                self.servers, self.owner = {}, os.getpid()
            if key not in self.servers:
                while len(self.servers) >= MAX_SERVERS:
                    oldest = self.servers.pop(next(iter(self.servers)))
                    if oldest is not None:
                        oldest.close()
                try:
                    self.servers[key] = ForkServer(env, cwd)
                except (OSError, ServerGone):
                    self.servers[key] = None
            else:
                self.servers[key] = self.servers.pop(key)       # the most recently used last
            return self.servers[key]

    def discard(self, server: ForkServer) -> None:
        """Ends and forgets a server that died or failed to answer; the next worker for its
        environment starts a new one."""
        with self.lock:
            for key, known in list(self.servers.items()):
                if known is server:
                    del self.servers[key]
        server.kill()

    def close_all(self) -> None:
        with self.lock:
            if os.getpid() == self.owner:
                for server in self.servers.values():
                    if server is not None:
                        server.close()
            self.servers = {}


SERVERS = ForkServers()
atexit.register(SERVERS.close_all)


# -- the server process ------------------------------------------------------------------------

@dataclass
class Child:
    pid: int
    pidfd: int
    reply: socket.socket


def run_child(request: dict, stderr_fd: int) -> int:
    """In the forked child: environment, limits, standard streams, then the worker's main; its
    exit code."""
    from . import worker
    os.environ.clear()
    os.environ.update(request["environment"])
    signal.signal(signal.SIGINT, signal.default_int_handler)      # as in a Python started afresh
    soft, hard = request["cpu_limits"]
    resource.setrlimit(resource.RLIMIT_CPU, (soft, hard))
    resource.setrlimit(resource.RLIMIT_AS, (request["memory_bytes"], request["memory_bytes"]))
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 0)
    os.dup2(devnull, 1)
    os.dup2(stderr_fd, 2)
    os.close(devnull)
    os.close(stderr_fd)
    sys.argv = [worker.__file__, *request["arguments"]]
    try:
        return worker.main(request["arguments"])
    except SystemExit as exc:          # argparse's refusal of the arguments, as in `python -m`
        code = exc.code
        if code is None or isinstance(code, int):
            return code or 0
        print(code, file=sys.stderr)
        return 1
    except BaseException:
        traceback.print_exc()
        return 1


def fork_child(request: dict, reply: socket.socket, stderr_fd: int, inherited: list) -> Child:
    """Forks the child of `request`; `inherited` are the server's sockets and pidfds, closed in it."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            for item in inherited + [reply]:
                if isinstance(item, int):
                    os.close(item)
                else:
                    item.close()
            code = run_child(request, stderr_fd)
        finally:
            for stream in (sys.stdout, sys.stderr):
                try:
                    stream.flush()
                except Exception:
                    pass
            os._exit(code)
    os.close(stderr_fd)
    return Child(pid, os.pidfd_open(pid), reply)


def serve(control: socket.socket) -> None:
    """Forks a worker for each request on `control`, until it closes."""
    children: dict[int, Child] = {}          # by pidfd
    with selectors.DefaultSelector() as selector:
        selector.register(control, selectors.EVENT_READ)
        control.sendall(READY)
        while True:
            for key, _ in selector.select():
                if key.fileobj is control:
                    try:
                        message, fds, _, _ = socket.recv_fds(control, MAX_MESSAGE_BYTES, 2)
                    except OSError:
                        message, fds = b"", []
                    if not message:
                        for child in children.values():
                            signal.pidfd_send_signal(child.pidfd, signal.SIGKILL)
                            os.waitpid(child.pid, 0)
                        return
                    reply, stderr_fd = socket.socket(fileno=fds[0]), fds[1]
                    request = json.loads(message)
                    inherited = [control, selector] + [c.reply for c in children.values()] + list(children)
                    try:
                        child = fork_child(request, reply, stderr_fd, inherited)
                    except OSError as exc:
                        os.close(stderr_fd)
                        send_quietly(reply, {"error": f"the fork server could not fork ({exc.strerror})"})
                        reply.close()
                        continue
                    children[child.pidfd] = child
                    selector.register(child.pidfd, selectors.EVENT_READ)
                    try:
                        socket.send_fds(reply, [json.dumps({"pid": child.pid}).encode()], [child.pidfd])
                    except OSError:
                        pass          # the grader is gone; it reaps below all the same
                else:
                    child = children.pop(key.fd)
                    selector.unregister(key.fd)
                    _, status, usage = os.wait4(child.pid, 0)
                    send_quietly(child.reply, {"status": status, "cpu_seconds": usage.ru_utime + usage.ru_stime,
                                               "peak_resident_bytes": usage.ru_maxrss * 1024})
                    child.reply.close()
                    os.close(child.pidfd)


def send_quietly(reply: socket.socket, message: dict) -> None:
    try:
        reply.send(json.dumps(message).encode())
    except OSError:
        pass                  # the grader stopped waiting (interrupted): nobody to tell


def main() -> None:
    control = socket.socket(fileno=int(sys.argv[1]))
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # Ctrl-C is the grader's: it closes the socket
    try:
        os.close(os.pidfd_open(os.getpid()))
    except OSError:
        return                # no pidfds (a kernel before 5.3, a sandbox): the grader spawns its workers
    from . import worker        # the imports every child then has, and what it parses alike
    try:
        worker.read_ahead()
    except (OSError, ValueError):   # a file that cannot be read is each worker's to report
        pass
    # The imported objects out of the collector's reach: a collection in a child would write to
    # each of them, copying the memory pages it shares with the server.
    gc.freeze()
    serve(control)


if __name__ == "__main__":
    main()
