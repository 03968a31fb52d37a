"""Writing the files a user names: one output helper for every file, edge cases right.

:func:`check_writable` (or :class:`OutputSet` for several files) is called before a command
does its work, so a path that cannot be written fails in a second; writing goes by its kind:

* a regular file or a new name: a temporary file in the same folder, renamed over it at the end
  (a failure never leaves a partial file); an existing file keeps its mode, a new one gets
  ``0666 & ~umask`` like any other program's output;
* a symlink: written through, to its target (the link stays a link);
* a FIFO, a character device, a socket: written directly (never replaced), a write error
  (``/dev/full``) reported; a FIFO once something reads it (said on stderr after 2 s);
* a folder: refused.

:class:`OutputSet` commits all files of one command together at the end, or none of them
(input is ``alpha69.readers``'s).
"""

from __future__ import annotations

import errno
import os
import shutil
import stat
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from alpha69.errors import UserError

__all__ = ["check_writable", "check_folder", "Output", "OutputSet", "atomic_path",
           "write_text_atomic"]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _probe(folder: Path) -> str | None:
    """Why a file cannot be made in ``folder`` (None if it can). A real try, not ``os.access``,
    which says yes to root everywhere (even in /proc)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".alpha69-probe.", dir=folder)
    except OSError as exc:
        return _reason(exc)
    os.close(fd)
    os.unlink(tmp)
    return None


class Output:
    """One output file, checked when made (:func:`check_writable`).

    ``with out.writing() as tmp:`` gives a path to write; on success it becomes the output.
    Inside an :class:`OutputSet`, :meth:`stage` writes the temporary file and the set commits.
    """

    def __init__(self, path: str | os.PathLike, suffix: str = ""):
        self.path = Path(path)
        self.suffix = suffix
        self.name = str(path)
        self._tmp: Path | None = None
        self._tmpdir: str | None = None
        self.target, self.special = self._check()

    def _err(self, message: str) -> UserError:
        return UserError(message, file=self.name)

    def _check(self) -> tuple[Path, bool]:
        if not str(self.path):
            raise self._err("empty output path")
        try:
            target = self.path.resolve()          # through every symlink
        except (OSError, RuntimeError) as exc:     # a symlink loop
            raise self._err(f"cannot write: {getattr(exc, 'strerror', None) or exc}") from None
        try:
            st = os.stat(target)
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise self._err(f"cannot write: {_reason(exc)}") from None
        if st is not None and stat.S_ISDIR(st.st_mode):
            raise self._err("cannot write: is a directory")
        if st is not None and not stat.S_ISREG(st.st_mode):     # FIFO, device, socket
            if not os.access(target, os.W_OK):
                raise self._err("cannot write: permission denied")
            return target, True
        if st is not None and not os.access(target, os.W_OK):   # as `>` would refuse it
            raise self._err("cannot write: the file is read-only")
        folder = target.parent
        if not folder.is_dir():
            raise self._err(f"cannot write: folder {folder} does not exist")
        why = _probe(folder)
        if why:
            raise self._err(f"cannot write in folder {folder}: {why}")
        return target, False

    # --- writing -------------------------------------------------------------------------------
    def stage(self) -> Path:
        """A fresh temporary path to write the output into (removed again by :meth:`discard`)."""
        self.discard()
        try:
            if self.special:
                self._tmpdir = tempfile.mkdtemp(prefix="alpha69.")
                self._tmp = Path(self._tmpdir) / ("out" + self.suffix)
            else:
                fd, tmp = tempfile.mkstemp(prefix=f".{self.target.name}.",
                                           suffix=self.suffix + ".tmp", dir=self.target.parent)
                os.close(fd)
                self._tmp = Path(tmp)
        except OSError as exc:
            raise self._err(f"cannot write: {_reason(exc)}") from None
        return self._tmp

    def commit(self) -> None:
        """Move the staged temporary file onto the output (or copy it into a special file)."""
        if self._tmp is None:
            raise RuntimeError(f"{self.name}: nothing staged")
        try:
            if self.special:
                self._copy_into_special()
            else:
                try:
                    mode = stat.S_IMODE(os.stat(self.target).st_mode)
                except FileNotFoundError:
                    mode = 0o666 & ~_umask()
                os.chmod(self._tmp, mode)
                os.replace(self._tmp, self.target)
                self._tmp = None
        except OSError as exc:
            raise self._err(f"cannot write: {_reason(exc)}") from None
        finally:
            self.discard()

    def _copy_into_special(self) -> None:
        # O_WRONLY without O_CREAT: if the FIFO or device has gone, fail rather than create a file
        fd = _open_fifo(self.target, self.name) if stat.S_ISFIFO(os.stat(self.target).st_mode) \
            else os.open(self.target, os.O_WRONLY)
        with open(fd, "wb", closefd=True) as dst, open(self._tmp, "rb") as src:
            shutil.copyfileobj(src, dst)

    def discard(self) -> None:
        if self._tmp is not None:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None
        if self._tmpdir is not None:
            shutil.rmtree(self._tmpdir, ignore_errors=True)
            self._tmpdir = None

    @contextmanager
    def writing(self):
        """Yield a temporary path; on success it becomes the output, on any failure it goes."""
        tmp = self.stage()
        try:
            yield tmp
        except OSError as exc:
            self.discard()
            raise self._err(f"cannot write: {_reason(exc)}") from None
        except BaseException:
            self.discard()
            raise
        self.commit()

    def write_text(self, text: str) -> None:
        with self.writing() as tmp:
            with open(tmp, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)

    def __str__(self) -> str:
        return self.name


def _open_fifo(path: Path, name: str, notice_s: float = 2.0) -> int:
    """A FIFO opened once something reads it, as ``>`` would, but interruptibly, and saying on
    stderr what the command waits for when no reader has come within ``notice_s``."""
    t0, said = time.monotonic(), False
    while True:
        try:
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
        except OSError as exc:
            if exc.errno != errno.ENXIO:            # ENXIO: no reader yet
                raise
            if not said and time.monotonic() - t0 > notice_s:
                print(f"alpha69: {name}: waiting for a reader of the FIFO (Ctrl-C to stop)",
                      file=sys.stderr)
                said = True
            time.sleep(0.05)
        else:
            os.set_blocking(fd, True)
            return fd


def _identity(path) -> tuple | None:
    """(device, inode) of the file ``path`` names, through symlinks; None if there is none."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino)


def check_writable(path: str | os.PathLike, suffix: str = "", inputs=()) -> Output:
    """Check now that ``path`` can be written and is none of ``inputs`` (raise
    :class:`UserError` if not); return the :class:`Output` that writes it later."""
    if inputs:
        return OutputSet(inputs).add(path, suffix)
    return Output(path, suffix)


def check_folder(path: str | os.PathLike) -> Path:
    """Check that ``path`` is a folder that exists or can be made (its nearest existing ancestor
    is a writable folder); it is made when the outputs are committed. Return it as a Path."""
    p = Path(path)
    probe = p
    while True:
        try:
            st = os.stat(probe)
        except (FileNotFoundError, NotADirectoryError):
            if probe.parent == probe:
                break
            probe = probe.parent
            continue
        except OSError as exc:
            raise UserError(f"cannot write: {_reason(exc)}", file=str(p)) from None
        if not stat.S_ISDIR(st.st_mode):
            what = "is not a folder" if probe == p else f"{probe} is not a folder"
            raise UserError(f"cannot write into it: {what}", file=str(p))
        why = _probe(probe)
        if why and probe != p:
            raise UserError(f"cannot make the folder in {probe}: {why}", file=str(p))
        if why:
            raise UserError(f"cannot write into the folder: {why}", file=str(p))
        break
    return p


def _make_folder(p: Path) -> None:
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot make the folder: {_reason(exc)}", file=str(p)) from None


class OutputSet:
    """All output files of one command, checked when added, written together at the end.

    ::

        outs = OutputSet()
        csv = outs.add("build/run/frames.csv")        # checked now, before the work
        ...                                            # the work
        with outs:                                     # all or nothing
            write(csv.stage()); plot(png.stage())

    Leaving the ``with`` normally commits every staged file; an exception removes them all and
    leaves every existing output as it was. Files in folders not yet made are added with
    ``add(path, folder=...)``: the folder is checked now and made at the commit.

    ``inputs``: the files the command reads. An output that is the same file as one of them, or
    as another output (the same device and inode, through symlinks; for a file not made yet, the
    same resolved path), is refused when added: a command never writes over its own input.
    """

    def __init__(self, inputs=()) -> None:
        self.outputs: list[Output] = []
        self._folders: list[Path] = []
        self._inputs = {k: str(p) for p in inputs if p is not None
                        for k in [_identity(p)] if k is not None}
        self._seen: dict[tuple, str] = {}
        self._made: list[Path] = []

    def add(self, path: str | os.PathLike, suffix: str = "", *,
            folder: str | os.PathLike | None = None) -> Output:
        if folder is not None:
            f = check_folder(folder)
            if not f.is_dir():
                self._folders.append(f)
                out = _Deferred(Path(path), suffix, f)
                self._distinct(out, ("new", str(Path(path).absolute())))
                self.outputs.append(out)
                return out
        out = Output(path, suffix)
        if not out.special:                  # a device or a FIFO may take several outputs
            self._distinct(out, _identity(out.target) or ("new", str(out.target)))
        self.outputs.append(out)
        return out

    def _distinct(self, out: Output, key: tuple) -> None:
        if key in self._inputs:
            raise out._err(f"is also an input of this command ({self._inputs[key]}): refusing to "
                           "write over it")
        if key in self._seen:
            raise out._err(f"is named as two outputs of this command (also "
                           f"{self._seen[key]}): give each its own file")
        self._seen[key] = out.name

    def __enter__(self) -> "OutputSet":
        for f in self._folders:
            missing = []
            probe = f
            while not probe.exists() and probe.parent != probe:
                missing.append(probe)
                probe = probe.parent
            _make_folder(f)
            self._made += reversed(missing)          # outermost first; removed innermost first
        for out in self.outputs:
            if isinstance(out, _Deferred):
                out.resolve_now()
        return self

    def __exit__(self, kind, exc, tb) -> bool:
        if kind is not None:
            self.discard()
            self._unmake_folders()
            if issubclass(kind, OSError):
                raise UserError(f"cannot write: {_reason(exc)}") from None
            return False
        # a device or a FIFO first: it is the one that can still fail (a full device, a reader
        # gone); the regular files then arrive by renames, so they appear only if it took
        staged = sorted((o for o in self.outputs if o._tmp is not None),
                        key=lambda o: not o.special)
        done = False
        try:
            for out in staged:
                out.commit()
            done = True
        finally:
            self.discard()
            if not done:
                self._unmake_folders()
        return False

    def _unmake_folders(self) -> None:
        """The folders this set made, removed again if nothing landed in them."""
        for f in reversed(self._made):
            try:
                f.rmdir()
            except OSError:
                pass

    def discard(self) -> None:
        for out in self.outputs:
            out.discard()

    @contextmanager
    def pending(self):
        """Around the work that stages files before the set commits (a waveform written while
        the run runs): on an error or Ctrl-C, whatever was staged goes again."""
        try:
            yield self
        except BaseException:
            self.discard()
            self._unmake_folders()
            raise


class _Deferred(Output):
    """An output in a folder that does not exist yet: checked as a folder now, as a file once the
    folder is made."""

    def __init__(self, path: Path, suffix: str, folder: Path):
        self.path, self.suffix, self.name = path, suffix, str(path)
        self._tmp = self._tmpdir = None
        self.folder = folder
        self.target, self.special = path, False

    def resolve_now(self) -> None:
        self.target, self.special = self._check()

    def stage(self) -> Path:
        if not self.folder.is_dir():                 # staged before the set's commit
            _make_folder(self.folder)
        self.resolve_now()
        return super().stage()


# --- the one-call forms -------------------------------------------------------------------------

@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ""):
    """Yield a temporary path; on success it becomes ``path`` (see the module docstring for
    symlinks, FIFOs and devices); on any failure it is removed. Errors are UserErrors."""
    with Output(path, suffix).writing() as tmp:
        yield tmp


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` all at once or not at all."""
    Output(path).write_text(text)
