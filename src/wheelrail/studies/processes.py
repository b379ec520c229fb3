"""The local machine of a parameter study: its cores, its worker processes, its temporary
folders.

* :func:`cpu_count`: the cores this process may run on;
* :class:`PoolStarter`: a process pool (``forkserver`` or ``spawn``) started in the
  background while the Green's functions are computed; a worker ignores Ctrl-C and exits
  when the study's process has died;
* :func:`unguarded_script`: whether :func:`wheelrail.sweep` is called from a script's top
  level outside ``if __name__ == "__main__":`` (its workers would run the script again);
* :func:`study_folder`: a temporary folder ``wheelrail-sweep-HOST-PID-*`` for the study's
  table files, removed when the study ends (also at exit); :func:`remove_stale_folders`
  removes those of studies that were killed (:func:`process_alive`).
"""

from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import re
import shutil
import signal
import socket
import tempfile
import threading
import time
from pathlib import Path

__all__ = ["cpu_count", "process_alive", "unguarded_script", "PoolStarter", "study_folder",
           "remove_folder", "remove_stale_folders"]


# ---------------------------------------------------------------------------------- workers
def process_alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie.

    Parameters
    ----------
    pid : int
        A process id.
    """
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            state = fh.read().rsplit(b")", 1)[1].split()[0]
        return state not in (b"Z", b"X")
    except (OSError, IndexError):
        return True


def _worker_init(main_pid: int) -> None:
    """Pool worker set-up: leave Ctrl-C to the study's process; exit when it has died.

    Without the watch a worker of a SIGKILLed study would wait for work forever (its parent
    is the forkserver, which in turn waits for its workers).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while True:
            time.sleep(1.0)
            if not process_alive(main_pid):
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="wheelrail-parent-watch").start()


def _is_main_guard(node) -> bool:
    """Whether the ast node is ``if __name__ == "__main__":`` (either side)."""
    import ast

    t = getattr(node, "test", None)
    if not (isinstance(node, ast.If) and isinstance(t, ast.Compare) and len(t.ops) == 1
            and isinstance(t.ops[0], ast.Eq)):
        return False
    sides = [t.left, t.comparators[0]]
    names = [x.id for x in sides if isinstance(x, ast.Name)]
    consts = [x.value for x in sides if isinstance(x, ast.Constant)]
    return names == ["__name__"] and consts == ["__main__"]


def unguarded_script() -> str | None:
    """The main script [path] when this call comes from its top-level code outside an
    ``if __name__ == "__main__":`` block, else None.

    Worker processes (spawn, forkserver) import the main script again; such a call would run
    there again and fail, so the study runs serially instead (:func:`wheelrail.sweep`).  The
    script's source is parsed (:mod:`ast`) to find its guard blocks; a script that cannot be
    read counts as guarded.
    """
    import ast
    import sys

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or not path:
        return None                        # python -c, an interactive session, a notebook
    frame = sys._getframe(1)
    line = None
    while frame is not None:
        if frame.f_globals is vars(main) and frame.f_code.co_name == "<module>":
            line = frame.f_lineno
        frame = frame.f_back
    if line is None:
        return None
    try:
        tree = ast.parse(Path(path).read_text(), filename=str(path))
    except (OSError, SyntaxError, ValueError, UnicodeDecodeError):
        return None
    for node in tree.body:
        if _is_main_guard(node) and node.lineno <= line <= (node.end_lineno or node.lineno):
            return None
    return str(path)


def _mp_context():
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["wheelrail.studies"])
        return ctx
    return mp.get_context("spawn")


def cpu_count() -> int:
    """CPU cores [-] this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _worker_ready() -> int:
    return os.getpid()


# ---------------------------------------------------------------------------------- temporary files
_FOLDER_PREFIX = "wheelrail-sweep-"
_OWN_FOLDERS: set = set()


def _host_tag() -> str:
    """This machine's name as it appears in the temporary folders (letters, digits, -)."""
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:32] or "host"


def _remove_own_folders() -> None:
    for path in list(_OWN_FOLDERS):
        remove_folder(path)


atexit.register(_remove_own_folders)


def remove_folder(path: Path) -> None:
    """Remove a temporary folder of the study (:func:`study_folder`) and all in it.

    Parameters
    ----------
    path : Path
    """
    shutil.rmtree(path, ignore_errors=True)
    _OWN_FOLDERS.discard(path)


def remove_stale_folders(root=None) -> list:
    """Remove the temporary folders of studies on this machine whose process no longer runs
    (killed); returns them.  A folder of another user or machine is left alone.

    Parameters
    ----------
    root : str or Path, optional
        Where to look; default the temporary folder (:func:`tempfile.gettempdir`).
    """
    root = Path(tempfile.gettempdir() if root is None else root)
    pattern = re.compile(re.escape(_FOLDER_PREFIX + _host_tag()) + r"-(\d+)-[A-Za-z0-9_]+")
    removed = []
    try:
        entries = list(root.iterdir())
    except OSError:
        return removed
    for p in entries:
        m = pattern.fullmatch(p.name)
        if m is None or int(m.group(1)) == os.getpid():
            continue
        try:
            if not p.is_dir() or p.stat().st_uid != os.getuid():
                continue
        except OSError:
            continue
        if not process_alive(int(m.group(1))):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed


def study_folder() -> Path:
    """A new temporary folder for the study's table files, ``wheelrail-sweep-HOST-PID-*``,
    removed at exit if the study does not remove it itself; stale ones go first."""
    remove_stale_folders()
    path = Path(tempfile.mkdtemp(prefix=f"{_FOLDER_PREFIX}{_host_tag()}-{os.getpid()}-"))
    _OWN_FOLDERS.add(path)
    return path



class PoolStarter(threading.Thread):
    """Starts a process pool in the background (while the Green's functions are computed).

    Parameters
    ----------
    workers : int
        Worker processes [-].
    """

    def __init__(self, workers: int):
        super().__init__(daemon=True, name="wheelrail-pool-start")
        self.workers = workers
        self.pool = None
        self.error = None
        self.start()

    def run(self):
        """Start the pool (the thread's work)."""
        from concurrent.futures import ProcessPoolExecutor

        try:
            ex = ProcessPoolExecutor(max_workers=self.workers, mp_context=_mp_context(),
                                     initializer=_worker_init, initargs=(os.getpid(),))
            self.pool = ex
            for _ in range(self.workers):
                ex.submit(_worker_ready)
        except BaseException as exc:   # re-raised in the main thread by get()
            self.error = exc

    def get(self):
        """The pool, once started."""
        self.join()
        if self.error is not None:
            raise self.error
        return self.pool

    def shutdown(self):
        """Stop the pool: wait for the running tasks, cancel the others."""
        self.join()
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


