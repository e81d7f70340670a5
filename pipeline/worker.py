"""A fork server for the workflow's jobs: each job's process starts without importing pandas, pyarrow,
pandera and matplotlib again.

Every Snakemake job is a ``python -m pipeline <subcommand>`` process.  Starting Python and importing the
scientific stack costs about 1 s of CPU per job, more than most jobs' work; the bundled example has about
50 jobs.  With the worker enabled (the workflow's ``worker: true``, which sets :data:`ENV` for its jobs), a
job's ``python -m pipeline`` is a thin client instead:

1. it looks for a server of *this* installation: the socket is named after a digest of the interpreter, the
   package's files (path, size, modification time of every file below ``pipeline/`` and ``schemas/``) and
   the environment variables read at import time (``NUMBA_*``, ``HDV_CO2_*``, ``PYTHON*``, thread and locale
   settings; :func:`server_key`).  Editing the package or changing those variables therefore starts a new
   server; an old one ends after :data:`IDLE_S` seconds without work;
2. without a server it starts one in the background and runs the job itself, in-process, as without the
   worker (so a first job never waits for a server to import);
3. with a server it sends its arguments, working directory, environment, umask and its standard input,
   output and error (the file descriptors themselves, ``socket.send_fds``); the server ``fork()``\\ s a child
   that takes over those descriptors, directory and environment and runs :func:`pipeline.cli.main` - the
   same code as in-process, in a copy of a process that has already imported everything; the client waits
   and exits with the child's exit status.  Signals the client receives (Snakemake cancelling a job) are
   passed on to the child, and a client that disappears has its child terminated.

The server imports the scientific stack single-threaded (one OpenBLAS/OpenMP thread, no jemalloc background
thread) and refuses to serve if any other thread runs, since only the forking thread survives a ``fork()``.
Each job runs in a fresh child: no state passes from one job to the next.  Artifacts are the same bytes
with and without the worker (``tests/test_portable.py`` runs the example both ways).  Not used under SLURM
(``SLURM_JOB_ID`` set: each job is its own allocation) or where ``socket.send_fds`` is missing (non-POSIX).

    python -m pipeline.worker status|stop     # this installation's server, for the current environment
"""
from __future__ import annotations

import errno
import hashlib
import json
import os
import signal
import socket
import struct
import sys
import tempfile
import time
from pathlib import Path

#: Environment variable that enables the worker for ``python -m pipeline`` (``1``; anything else: off).
ENV = "HDV_CO2_WORKER"
#: When set to a file path: the server writes its job count and CPU time (its own and its children's), and each
#: job's arguments, CPU time, start and end (epoch seconds) there as JSON when it ends
#: (``benchmarks/cold_start.py``: the jobs' CPU time is not the client processes').
STATS_ENV = "HDV_CO2_WORKER_STATS"
#: Seconds a server without jobs stays up.
IDLE_S = 20.0
#: Environment variables read when modules are imported: part of the server's identity.
KEY_PREFIXES = ("NUMBA_", "HDV_CO2_", "PYTHON", "OPENBLAS_", "OMP_", "MKL_", "NUMEXPR_", "ARROW_", "JE_",
                "MPL", "LC_", "LANG", "TZ")
#: Variables of the prefixes above that are read when a job runs, not at import: not part of the identity
#: (the enabling switch, the study's roots of :mod:`pipeline.provenance`, the statistics file).
KEY_EXCLUDED = (ENV, "HDV_CO2_INPUTS", "HDV_CO2_RESULTS")
#: Set in the server before it imports anything: no helper threads that a ``fork()`` would lose.
SINGLE_THREADED = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                   "NUMEXPR_MAX_THREADS": "1", "NUMEXPR_NUM_THREADS": "1",
                   "JE_ARROW_MALLOC_CONF": "background_thread:false"}
#: Modules the server imports before it serves (the subcommands' modules are added from :mod:`pipeline.cli`).
PRELOAD = ("numpy", "pandas", "pyarrow", "pyarrow.parquet", "pandera.pandas", "scipy.spatial", "jinja2",
           "matplotlib", "matplotlib.figure", "matplotlib.backends.backend_svg", "contourpy")

_HEADER = struct.Struct("!I")


def enabled(environ=None) -> bool:
    """Whether ``python -m pipeline`` should use the worker in this environment."""
    env = os.environ if environ is None else environ
    return (env.get(ENV, "") == "1" and not env.get("SLURM_JOB_ID") and hasattr(socket, "send_fds")
            and hasattr(os, "fork"))


def _package_dirs() -> list[Path]:
    """The folders of the package's code and data, without importing anything of it."""
    import importlib.util

    here = Path(__file__).resolve().parent
    dirs = [here]
    spec = importlib.util.find_spec("pipeline.schemas")
    if spec is not None and spec.submodule_search_locations:
        dirs += [Path(p).resolve() for p in spec.submodule_search_locations]
    return dirs


def server_key(environ=None) -> str:
    """Digest naming the server that may run a job of this interpreter, code and environment."""
    env = os.environ if environ is None else environ
    h = hashlib.sha256()
    h.update(f"{sys.executable}\0{sys.version}\0{os.getuid()}\0".encode())
    for k in sorted(env):
        if k.startswith(KEY_PREFIXES) and k not in KEY_EXCLUDED:
            h.update(f"{k}={env[k]}\0".encode())
    for root in _package_dirs():
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            for name in sorted(filenames):
                p = os.path.join(dirpath, name)
                try:
                    st = os.stat(p)
                except OSError:
                    continue
                h.update(f"{p}\0{st.st_size}\0{st.st_mtime_ns}\0".encode())
    return h.hexdigest()[:20]


def socket_path(key: str, environ=None) -> Path:
    """``<runtime dir>/hdv-co2-pipeline-<uid>/<key>.sock`` (a private folder; short enough for AF_UNIX)."""
    env = os.environ if environ is None else environ
    base = env.get("XDG_RUNTIME_DIR") or tempfile.gettempdir()
    folder = Path(base, f"hdv-co2-pipeline-{os.getuid()}")
    if len(str(folder)) > 80:
        folder = Path("/tmp", f"hdv-co2-pipeline-{os.getuid()}")
    return folder / f"{key}.sock"


def _private_folder(folder: Path) -> bool:
    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        st = folder.stat()
    except OSError:
        return False
    return st.st_uid == os.getuid() and (st.st_mode & 0o077) == 0


# ------------------------------------------------------------------------------------------------
# Client


def _send(sock: socket.socket, payload: bytes, fds=()) -> None:
    data = _HEADER.pack(len(payload)) + payload
    if fds:
        sent = socket.send_fds(sock, [data[:4096]], list(fds))
        data = data[sent:]
    if data:
        sock.sendall(data)


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = bytearray()
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("connection closed")
        buf += chunk
    return bytes(buf)


def _start_server(path: Path, key: str) -> None:
    """Start a server for ``key`` in the background (its own session, no inherited output)."""
    import subprocess

    env = dict(os.environ)
    env.pop(ENV, None)
    try:
        # started where the client runs, so that the server's import path is the client's
        subprocess.Popen([sys.executable, "-m", "pipeline.worker", "serve", str(path), key], env=env,
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True, close_fds=True)
    except OSError:
        pass


def run(argv: list[str]) -> int | None:
    """Run ``python -m pipeline <argv>`` in a server's child; ``None`` when the caller should run it itself."""
    key = server_key()
    path = socket_path(key)
    if not _private_folder(path.parent):
        return None
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(str(path))
    except OSError as exc:
        sock.close()
        if exc.errno in (errno.ENOENT, errno.ECONNREFUSED):
            _start_server(path, key)
        return None
    request = {"argv0": sys.argv[0], "argv": list(argv), "cwd": os.getcwd(), "env": dict(os.environ), "umask": _umask()}
    try:
        _send(sock, json.dumps(request).encode(), fds=(0, 1, 2))
        pid = struct.unpack("!i", _recv_exact(sock, 4))[0]
    except (OSError, ConnectionError, struct.error):
        sock.close()
        return None  # the server did not take the job: run it here
    if pid <= 0:
        sock.close()
        return None

    def forward(signum, _frame):
        try:
            os.kill(pid, signum)
        except OSError:
            pass

    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2):
        signal.signal(sig, forward)
    try:  # a forwarded signal does not interrupt the wait (PEP 475: recv is retried)
        status = struct.unpack("!i", _recv_exact(sock, 4))[0]
    except (OSError, ConnectionError):
        print(f"ERROR: the worker process running this job ({pid}) was lost", file=sys.stderr)
        return 1
    finally:
        sock.close()
    return status


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# ------------------------------------------------------------------------------------------------
# Server


def _preload() -> None:
    import importlib
    import io

    from . import cli

    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    for module, _ in cli.SUBCOMMANDS.values():
        importlib.import_module(module)
    from .sim import aot

    aot.kernel_entry()
    # the caches every job fills the same way: JSON Schemas of the YAML inputs, compiled report templates
    from .io.yamlschema import json_schema
    from .report.render import environment
    from .schemas import SCHEMA_DIR

    for schema in sorted(SCHEMA_DIR.glob("*.schema.yaml")):
        json_schema(schema.name[: -len(".schema.yaml")])
    env = environment()
    for template in env.list_templates(extensions=["j2"]):
        env.get_template(template)
    # pandera registers its pandas backends (and imports hypothesis) at the first validation: every ingest
    # job and every declaration would otherwise pay about 0.35 s of CPU for it
    import pandas as pd
    import pandera.pandas as pa

    pa.DataFrameSchema({"x": pa.Column(float, pa.Check.ge(0.0))}).validate(pd.DataFrame({"x": [1.0]}), lazy=True)
    # fonts and text layout caches: the first figure of a report would otherwise pay for them
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="x")
    ax.set_title("x")
    ax.legend()
    fig.savefig(io.StringIO(), format="svg")


def _threads() -> int:
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        import threading

        return threading.active_count()


def _run_child(conn: socket.socket, inherited: list[int], request: dict, fds: list[int]) -> None:
    """In the forked child: become the job's process and run it; never returns."""
    code = 1
    try:
        signal.set_wakeup_fd(-1)
        for fd in inherited:
            try:
                os.close(fd)
            except OSError:
                pass
        conn.close()
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGCHLD,
                    signal.SIGUSR1, signal.SIGUSR2):
            signal.signal(sig, signal.default_int_handler if sig == signal.SIGINT else signal.SIG_DFL)
        for target, fd in enumerate(fds[:3]):
            os.dup2(fd, target)
        for fd in fds:
            if fd > 2:
                os.close(fd)
        os.chdir(request["cwd"])
        os.umask(int(request["umask"]))
        os.environ.clear()
        os.environ.update(request["env"])
        sys.argv = [request["argv0"], *request["argv"]]
        from .cli import main

        try:
            code = int(main(list(request["argv"])) or 0)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            if not isinstance(exc.code, (int, type(None))):
                print(exc.code, file=sys.stderr)
        except KeyboardInterrupt:
            code = 130
        except BaseException:  # noqa: BLE001 - as the interpreter would: traceback on stderr, status 1
            import traceback

            traceback.print_exc()
            code = 1
        import atexit

        atexit._run_exitfuncs()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:  # noqa: BLE001
                pass
        os._exit(code)


def serve(path: Path, key: str, idle_s: float = IDLE_S) -> int:
    """Serve jobs on the socket ``path`` until idle for ``idle_s`` seconds (one server per ``key``)."""
    import fcntl
    import selectors

    if not _private_folder(path.parent):
        return 1
    lock = open(path.with_suffix(".lock"), "a+")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return 0  # another server of this key is starting or running
    lock.truncate(0)
    lock.write(str(os.getpid()))
    lock.flush()
    _preload()
    if _threads() != 1:
        return 1  # a library started a thread: forking would be unsafe
    try:
        path.unlink()
    except FileNotFoundError:
        pass
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(str(path))
    os.chmod(path, 0o600)
    listener.listen(64)
    listener.setblocking(False)
    rfd, wfd = os.pipe()
    os.set_blocking(wfd, False)
    signal.set_wakeup_fd(wfd)
    signal.signal(signal.SIGCHLD, lambda *_: None)
    signal.signal(signal.SIGTERM, lambda *_: None)
    sel = selectors.DefaultSelector()
    sel.register(listener, selectors.EVENT_READ, "accept")
    sel.register(rfd, selectors.EVENT_READ, "signal")
    # pid -> the client's connection, the job's arguments, its start (epoch seconds, for the statistics)
    children: dict[int, tuple[socket.socket, list[str], float]] = {}
    done: list[dict] = []  # the ended jobs, for the statistics
    last_activity = time.monotonic()
    stopping = False
    try:
        while True:
            timeout = max(0.1, idle_s - (time.monotonic() - last_activity))
            for sk, _ in sel.select(timeout=timeout):
                if sk.data == "accept":
                    try:
                        conn, _ = listener.accept()
                    except BlockingIOError:
                        continue
                    last_activity = time.monotonic()
                    inherited = [listener.fileno(), rfd, wfd, sel.fileno(),
                                 *(c.fileno() for c, _, _ in children.values())]
                    taken = _take_job(conn, inherited)
                    if taken is None:
                        continue
                    pid, argv = taken
                    children[pid] = (conn, argv, time.time())
                    sel.register(conn, selectors.EVENT_READ, pid)
                elif sk.data == "signal":
                    sigs = os.read(rfd, 512)
                    if signal.SIGTERM in sigs:
                        stopping = True
                else:  # a client closed its connection before its job ended
                    pid = sk.data
                    try:
                        os.kill(pid, signal.SIGTERM)
                    except OSError:
                        pass
                    sel.unregister(sk.fileobj)
            for pid, status, cpu_s in _reap():
                if pid not in children:
                    continue
                conn, argv, started = children.pop(pid)
                done.append({"argv": argv, "status": status, "cpu_s": round(cpu_s, 3),
                             "start": round(started, 3), "end": round(time.time(), 3)})
                try:
                    sel.unregister(conn)
                except (KeyError, ValueError):
                    pass
                try:
                    conn.sendall(struct.pack("!i", status))
                except OSError:
                    pass
                conn.close()
                last_activity = time.monotonic()
            if not children and (stopping or time.monotonic() - last_activity >= idle_s):
                break
    finally:
        try:
            path.unlink()  # this server's socket: the lock it holds keeps any other server of the key away
        except OSError:
            pass
        listener.close()
        _write_stats(done)
        lock.close()
    return 0


def _write_stats(done: list[dict]) -> None:
    target = os.environ.get(STATS_ENV)
    if not target:
        return
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    stats = {"jobs": len(done), "server_cpu_s": me.ru_utime + me.ru_stime, "jobs_cpu_s": kids.ru_utime + kids.ru_stime,
             "job_list": done}
    tmp = f"{target}.{os.getpid()}.tmp"
    with open(tmp, "w") as fh:
        json.dump(stats, fh)
    os.replace(tmp, target)


def _take_job(conn: socket.socket, inherited: list[int]) -> tuple[int, list[str]] | None:
    """Read a job request from ``conn`` and fork its child, which closes the server's descriptors
    ``inherited``; the child's pid (sent to the client too) and the job's arguments."""
    conn.setblocking(True)
    conn.settimeout(10.0)
    try:
        msg, fds, _flags, _addr = socket.recv_fds(conn, 4096, 3)
        if len(msg) < 4 or len(fds) != 3:
            raise ValueError("malformed request")
        size = _HEADER.unpack(msg[:4])[0]
        body = msg[4:]
        while len(body) < size:
            chunk = conn.recv(min(1 << 20, size - len(body)))
            if not chunk:
                raise ConnectionError("closed")
            body += chunk
        request = json.loads(body.decode())
    except (OSError, ValueError, ConnectionError):
        conn.close()
        return None
    conn.settimeout(None)
    pid = os.fork()
    if pid == 0:
        _run_child(conn, inherited, request, fds)
    for fd in fds:
        os.close(fd)
    try:
        conn.sendall(struct.pack("!i", pid))
    except OSError:
        pass
    return pid, list(request["argv"])


def _reap():
    """``(pid, exit status, CPU seconds)`` of every ended child (a signal ``n`` as status ``128 + n``, as a
    shell reports it)."""
    out = []
    while True:
        try:
            pid, status, usage = os.wait4(-1, os.WNOHANG)
        except ChildProcessError:
            break
        if pid == 0:
            break
        code = os.waitstatus_to_exitcode(status) if os.WIFEXITED(status) else 128 + os.WTERMSIG(status)
        out.append((pid, code, usage.ru_utime + usage.ru_stime))
    return out


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["serve"] and len(argv) == 3:
        if server_key() != argv[2]:
            return 1  # this process would import other code (or read another environment) than its clients
        os.environ.update(SINGLE_THREADED)
        return serve(Path(argv[1]), argv[2])
    if argv[:1] in (["status"], ["stop"]) and len(argv) == 1:
        key = server_key()
        path = socket_path(key)
        pid = _server_pid(path)
        print(f"worker {key}: {f'running (pid {pid})' if pid else 'not running'} ({path})")
        if pid and argv[0] == "stop":
            os.kill(pid, signal.SIGTERM)  # ends once its running jobs are done
        return 0
    print("usage: python -m pipeline.worker status|stop", file=sys.stderr)
    return 2


def _server_pid(path: Path) -> int | None:
    """Pid of the server holding the lock of ``path``, or ``None`` when none runs."""
    import fcntl

    try:
        fh = open(path.with_suffix(".lock"))
    except OSError:
        return None
    with fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            text = fh.read().strip()
            return int(text) if text.isdigit() else None
        fcntl.flock(fh, fcntl.LOCK_UN)
    return None


if __name__ == "__main__":
    raise SystemExit(main())
