"""A run directory belongs to its run: a lock, a manifest of what the run wrote, and nothing else touched.

`RunDirectory.claim(path, kind, planned, ...)` checks everything about the directory before anything in
it is removed: it is a directory (or can be made one), it is writable, no other run holds its lock
(`fcntl.flock` on `.lock`, which names the holder's PID and command), and it is either empty or a run
directory of the same kind, whose manifest lists what the earlier run wrote. A non-empty directory
without a manifest is someone else's and is refused; so is a planned output name that exists without an
earlier run having written it. Only `begin()` removes the earlier run's outputs (those not kept across
runs, like the experience store), after writing a manifest that claims every entry it may leave, so a
process killed at any moment leaves a directory the next run recognises as its own. `finish(status)`
records what was written and `release()` unlocks; a directory the claim created and never began is
removed again, so bad input leaves no trace. As a context manager (`with RunDirectory.claim(...) as d:
d.begin(); ...`) it finishes with "finished", "failed" or the signal's reason, and releases.

Errors are RunDirectoryError (an InputError: one line naming the option and the directory, exit 2).
"""
from __future__ import annotations

import errno
import fcntl
import glob
import json
import logging
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from types import TracebackType
from typing import Iterable

from executive.errors import InputError
from executive.stop_signals import StopRequested

log = logging.getLogger(__name__)

MANIFEST = "manifest.json"
LOCK = ".lock"
FORMAT = "objsearch-run-directory/1"
OWN_FILES = (MANIFEST, LOCK)
SHOWN_ENTRIES = 3  # entries a refusal lists of a directory that is not a run directory


class RunDirectoryError(InputError):
    """An output directory a run cannot use; the message names the option and the directory."""


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary file in the same directory and rename, so readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        os.fchmod(fd, 0o644)  # mkstemp's 0600 would hide reports from other users
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _reason(error: OSError) -> str:
    return error.strerror or type(error).__name__


def check_output_file(option: str, path: Path) -> None:
    """A file a command will write (a figure, an OWL export): its directory exists and is writable, and the
    path is not a directory. Raises InputError naming the option."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise InputError(f"{option} {path}: is a directory, not a file")
    if not parent.is_dir():
        what = "is not a directory" if parent.exists() else "does not exist"
        raise InputError(f"{option} {path}: the directory {parent} {what}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: the directory {parent} is not writable")


def _command_line() -> str:
    """This process's command as a user typed it (`python -m executive run ...`), for the lock and manifest."""
    program = Path(sys.argv[0]) if sys.argv and sys.argv[0] else Path("python")
    shown = f"python -m {program.parent.name}" if program.name == "__main__.py" else program.name
    text = " ".join([shown, *sys.argv[1:]])
    return text if len(text) <= 200 else text[:197] + "..."


def _plain_name(name: object) -> bool:
    """A manifest entry the run may remove: one path component inside the directory."""
    return isinstance(name, str) and name not in ("", ".", "..") and "/" not in name and "\0" not in name


class RunDirectory:
    """One run's claim on its output directory (use `claim`; a context manager that releases it)."""

    def __init__(self, path: Path, kind: str, option: str, planned: tuple[str, ...], kept: tuple[str, ...],
                 lock_fd: int, created: list[Path], made_lock: bool):
        self.path, self.kind, self.option = path, kind, option
        self.planned, self.kept = planned, kept
        self._lock_fd: int | None = lock_fd
        self._created = created  # directories the claim made (deepest last), removed again if never begun
        self._made_lock = made_lock  # the claim created the lock file: removed again if never begun
        self._previous: dict | None = None  # the earlier run's manifest, if any
        self.begun = False
        self.status: str | None = None  # set by finish
        self.started = time.time()

    # --- claiming -----------------------------------------------------------------------------
    @classmethod
    def claim(cls, path: Path | str, kind: str, planned: Iterable[str], kept: Iterable[str] = (),
              option: str = "--out") -> "RunDirectory":
        """Lock the directory for a run of `kind` that will write `planned` (replaced each run) and `kept`
        (kept and extended across runs); RunDirectoryError if it cannot be this run's."""
        path = Path(path)
        planned, kept = tuple(dict.fromkeys(planned)), tuple(dict.fromkeys(kept))
        where = f"{option} {path}"
        if path.exists() and not path.is_dir():
            raise RunDirectoryError(f"{where}: is a file, not a directory")
        created = cls._make(path, where)
        made_lock = not os.path.lexists(path / LOCK)
        try:
            lock_fd = cls._lock(path, where)
        except BaseException:
            cls._remove_created(created)
            raise
        directory = cls(path, kind, option, planned, kept, lock_fd, created, made_lock)
        try:
            directory._previous = cls._check_ownership(path, kind, planned, kept, where)
        except BaseException:
            directory.release()
            raise
        return directory

    @staticmethod
    def _make(path: Path, where: str) -> list[Path]:
        missing = []
        probe = path
        while not probe.exists():
            missing.append(probe)
            if probe.parent == probe:
                break
            probe = probe.parent
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            if isinstance(error, (FileExistsError, NotADirectoryError)) or error.errno == errno.ENOTDIR:
                raise RunDirectoryError(f"{where}: cannot be a directory (a part of the path is a file)") from None
            raise RunDirectoryError(f"{where}: cannot create the directory ({_reason(error)})") from None
        return missing[::-1]

    @staticmethod
    def _remove_created(created: list[Path]) -> None:
        for directory in reversed(created):
            try:
                directory.rmdir()
            except OSError:
                return  # not empty (someone else's now) or gone: leave it

    @staticmethod
    def _lock(path: Path, where: str) -> int:
        lock_path = path / LOCK
        for _ in range(10):
            try:
                fd = os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as error:
                raise RunDirectoryError(f"{where}: not writable ({_reason(error)})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 500, 0).decode("utf-8", "replace").strip()
                os.close(fd)
                raise RunDirectoryError(f"{where}: in use by another run ({holder or 'a process that is starting'})"
                                        ) from None
            try:
                same = os.fstat(fd).st_ino == os.stat(lock_path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the previous holder removed the file after we opened it: lock the new one
                os.close(fd)
                continue
            try:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"pid {os.getpid()}: {_command_line()}\n".encode(), 0)
            except OSError as error:
                os.close(fd)
                raise RunDirectoryError(f"{where}: not writable ({_reason(error)})") from None
            return fd
        raise RunDirectoryError(f"{where}: its lock file keeps changing; is another run starting there?")

    @staticmethod
    def _check_ownership(path: Path, kind: str, planned: tuple[str, ...], kept: tuple[str, ...],
                         where: str) -> dict | None:
        try:
            entries = sorted(entry.name for entry in path.iterdir()
                             if entry.name not in OWN_FILES and not entry.name.startswith(f".{MANIFEST}."))
        except OSError as error:
            raise RunDirectoryError(f"{where}: cannot list the directory ({_reason(error)})") from None
        manifest_path = path / MANIFEST
        if not manifest_path.exists():
            if entries:
                shown = ", ".join(entries[:SHOWN_ENTRIES]) + (", ..." if len(entries) > SHOWN_ENTRIES else "")
                raise RunDirectoryError(f"{where}: not empty and not a run directory (holds {shown}); "
                                        f"give a new or empty directory")
            return None
        try:
            manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
            raise RunDirectoryError(f"{where}: {MANIFEST} is not a run manifest ({error})") from None
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT \
                or not all(_plain_name(n) for n in [*manifest.get("outputs", []), *manifest.get("kept", [])]):
            raise RunDirectoryError(f"{where}: {MANIFEST} is not a run manifest of this program")
        if manifest.get("kind") != kind:
            raise RunDirectoryError(f"{where}: holds the outputs of a '{manifest.get('kind')}' run, "
                                    f"not of '{kind}'; give another directory")
        earlier = set(manifest.get("outputs", [])) | set(manifest.get("kept", []))
        foreign = [name for name in (*planned, *kept) if name not in earlier and os.path.lexists(path / name)]
        if foreign:
            raise RunDirectoryError(f"{where}: {foreign[0]} was not written by an earlier run; move it away")
        if manifest.get("status") == "running":
            log.warning("%s: the earlier run (%s) ended without finishing; replacing its outputs",
                        path, manifest.get("command", "?"))
        return manifest

    # --- the run's life -------------------------------------------------------------------------
    @property
    def earlier_run(self) -> dict | None:
        """The manifest of the earlier run of this kind in the directory (None: the directory was empty)."""
        return self._previous

    def begin(self) -> None:
        """Remove the earlier run's outputs (not the kept ones) and record this run as running."""
        earlier = [n for n in (self._previous or {}).get("outputs", []) if n not in self.kept]
        self._write_manifest("running", [*dict.fromkeys([*earlier, *self.planned])])
        for name in earlier:
            self._remove(self.path / name)
        self._remove_temporaries([*earlier, *self.planned])
        self._write_manifest("running", list(self.planned))
        self.begun = True
        self._previous = None

    def resume(self) -> None:
        """Continue the earlier run (a campaign's --resume): its outputs stay, this run records itself as running
        and claims them with its own."""
        earlier = (self._previous or {}).get("outputs", [])
        self.planned = tuple(dict.fromkeys([*earlier, *self.planned]))
        self._write_manifest("running", list(self.planned))
        self._remove_temporaries(self.planned)
        self.begun = True
        self._previous = None

    def _remove_temporaries(self, names: Iterable[str]) -> None:
        for name in dict.fromkeys([*names, MANIFEST]):
            for stale in self.path.glob(f".{glob.escape(name)}.*"):  # a temporary file a killed write left behind
                if stale.is_file():
                    stale.unlink(missing_ok=True)

    def add_outputs(self, names: Iterable[str]) -> None:
        """Outputs named only once the run knows them (one directory per trial): claimed before they are written."""
        new = [n for n in dict.fromkeys(names) if n not in self.planned]
        earlier = set((self._previous or {}).get("outputs", [])) | set((self._previous or {}).get("kept", []))
        for name in new:
            if not _plain_name(name):
                raise ValueError(f"output name {name!r} is not one entry of the directory")
            if name not in earlier and os.path.lexists(self.path / name):
                raise RunDirectoryError(f"{self.option} {self.path}: {name} was not written by an earlier run; "
                                        f"move it away")
        self.planned = (*self.planned, *new)
        if self.begun:
            self._write_manifest("running", list(self.planned))

    def finish(self, status: str) -> None:
        """Record the run's end and what it left (the planned outputs that exist)."""
        if self.begun:
            self._write_manifest(status, [n for n in self.planned if os.path.lexists(self.path / n)],
                                 finished=time.time())
            self.status = status

    def release(self) -> None:
        """Unlock; a lock file (and directory) this claim created for a run that never began is removed again."""
        if self._lock_fd is None:
            return
        if not self.begun and self._made_lock:
            (self.path / LOCK).unlink(missing_ok=True)
            self._remove_created(self._created)
        os.close(self._lock_fd)
        self._lock_fd = None

    def __enter__(self) -> "RunDirectory":
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        """Finish (if begun and not finished yet: "finished", the signal's "interrupted"/"terminated", or
        "failed") and release."""
        try:
            if self.begun and self.status is None:
                self.finish(value.reason if isinstance(value, StopRequested) else "failed" if value else "finished")
        finally:
            self.release()

    # --- helpers ------------------------------------------------------------------------------
    def _write_manifest(self, status: str, outputs: list[str], finished: float | None = None) -> None:
        document = {"format": FORMAT, "kind": self.kind, "status": status, "pid": os.getpid(),
                    "command": _command_line(), "started": _iso(self.started),
                    "finished": _iso(finished) if finished is not None else None,
                    "outputs": outputs, "kept": [n for n in self.kept]}
        write_atomic(self.path / MANIFEST, json.dumps(document, indent=2) + "\n")

    @staticmethod
    def _remove(entry: Path) -> None:
        if entry.is_symlink() or entry.is_file():
            entry.unlink(missing_ok=True)
        elif entry.is_dir():
            shutil.rmtree(entry)


def _iso(stamp: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(stamp))
