"""Writing a command's outputs as one whole set.

Everything a command writes is rendered in memory first (or, for a large file such as
results.json, while it is written into the temporary folder). The set is written
into a temporary sibling folder (``.NAME.XXXX.new`` beside ``NAME``) and swapped in
for the old folder by renames, under an exclusive lock on a sibling lock file
(``.NAME.lock``), so that:

* a reader sees either the previous set or the new one, never a half-written or
  mixed folder (on Linux the two folders are exchanged in one ``renameat2`` call;
  elsewhere the old folder is renamed away first, so for an instant there is none);
* files the run does not write are gone (a failing ``solve`` leaves no old gain
  files beside its new ``results.json``);
* two runs into one folder do not mix their files: the last to finish wins, whole;
* an interruption (Ctrl-C, a write error, a full disk) before the swap leaves the
  previous set as it was and removes the temporary folder.

Files and folders are created with the process's umask, as any file would be.

The folder replaced must be one fcs-design wrote (it holds the marker file
``.fcs-design``), an empty folder, or a folder holding only names fcs-design writes:
a run never deletes someone's other files because ``--out`` pointed at them. The
temporary folders a killed run leaves behind are removed only when their name is
exactly one this module makes for this folder (matched literally, never as a glob
of the user's name) and they hold the marker, which is written into a temporary
folder before anything else.

An output path that is a symbolic link to a folder is followed: the set is swapped
in at the link's target, and the link stays as it was. A link to nothing is refused.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path

from fcs_design.errors import InputError, OutputError

__all__ = ["MARKER", "check_output_folder", "write_all", "MAX_FOLDER_NAME_BYTES"]

MARKER = ".fcs-design"
MARKER_TEXT = "written by fcs-design; this folder is replaced as a whole\n"
# The temporary siblings are named .NAME.XXXXXXXX.new / .NAME.lock: the name must leave room
# for them within a file system's 255-byte name limit.
MAX_FOLDER_NAME_BYTES = 200
_TEMP_ALPHABET = set("abcdefghijklmnopqrstuvwxyz0123456789_")     # tempfile's random names
_OURS = {"results.json", "report.md", "gains.csv", "gains.json", "fcs_jsbsim.xml", MARKER}
_SYSTEM = ("/proc", "/sys", "/dev")


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def check_output_folder(folder):
    """Refuse an output folder that cannot or must not be replaced, before any work is done.

    Raises
    ------
    InputError
        (field ``--out``) when the path, or a folder on the way to it, is not a folder
        (a file, ``/dev/null``), lies under /proc, /sys or /dev, is the root, is a
        symbolic link to nothing, has a name too long for its temporary siblings, or is a
        folder holding files fcs-design did not write.
    """
    folder = Path(folder)
    try:
        _check_output_folder(folder)
    except OSError as exc:        # a name too long, a loop of links, a folder we may not list
        raise InputError(f"cannot use the output folder: {exc.strerror or exc}", file=_short(folder),
                         field="--out") from None


def _short(folder):
    text = str(folder)
    return text if len(text) <= 120 else text[:60] + "..." + text[-40:]


def _check_output_folder(folder):
    if len(os.fsencode(folder.name)) > MAX_FOLDER_NAME_BYTES:
        raise InputError(f"expected a folder name of at most {MAX_FOLDER_NAME_BYTES} bytes (its temporary "
                         f"siblings .NAME.XXXXXXXX.new must fit the file system), got "
                         f"{len(os.fsencode(folder.name))}", file=_short(folder), field="--out")
    if folder.is_symlink() and not folder.exists():
        raise InputError(f"the output folder is a symbolic link to {os.readlink(folder)!s:.80}, which does not "
                         "exist", file=_short(folder), field="--out")
    resolved = Path(os.path.realpath(folder))
    if resolved == Path(resolved.anchor) or str(resolved) in ("", "."):
        raise InputError("expected an output folder, got the file-system root", file=folder, field="--out")
    if any(str(resolved) == s or str(resolved).startswith(s + os.sep) for s in _SYSTEM):
        raise InputError(f"expected an output folder outside {', '.join(_SYSTEM)}, got {resolved}",
                         file=folder, field="--out")
    for p in [resolved, *resolved.parents]:
        if p.exists() and not p.is_dir():
            what = "a file" if p.is_file() else "not a folder"
            raise InputError(f"expected a folder to write into, but {p} is {what}", file=folder, field="--out")
    if resolved.is_dir():
        foreign = _foreign_entries(resolved)
        if "fly" in foreign and set(foreign) <= {"fly", ".fly.lock"} and (resolved / "fly" / MARKER).is_file():
            raise InputError("the folder holds fly/, the output of an older fcs-design fly (fly now writes "
                             "reports/<name>-fly/); move it away, solve would replace it", file=folder,
                             field="--out")
        if foreign:
            raise InputError(f"the folder holds {foreign[0]!s:.60}, which fcs-design did not write; refusing to "
                             "replace it (choose an empty or new folder)", file=folder, field="--out")


def _foreign_entries(folder):
    """Entries of an existing output folder that fcs-design did not write (empty if it is ours)."""
    if (folder / MARKER).is_file():
        return []
    foreign = []
    for entry in os.scandir(folder):
        if entry.name == "figures" and entry.is_dir(follow_symlinks=False):
            foreign += [f"figures/{e.name}" for e in os.scandir(entry.path)
                        if not (e.name.endswith(".png") and e.is_file(follow_symlinks=False))]
        elif entry.name not in _OURS or not entry.is_file(follow_symlinks=False):
            foreign.append(entry.name)
    return foreign


@contextlib.contextmanager
def _locked(parent, name):
    import fcntl

    fd = os.open(parent / f".{name}.lock", os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)     # releases the lock


@contextlib.contextmanager
def _no_interrupt():
    """Hold SIGINT back (raised as KeyboardInterrupt afterwards) while the folders are swapped.

    Blocking the signal in this thread is not enough: a process-directed SIGINT may be
    taken by another thread (a BLAS or CasADi worker), and Python then raises it in this
    one at once. So the handler is replaced too, by one that only notes the signal.
    """
    main = threading.current_thread() is threading.main_thread() and hasattr(signal, "pthread_sigmask")
    caught = []
    if main:
        previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        if main:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})    # a held-back SIGINT is noted now
            signal.signal(signal.SIGINT, previous)
    if caught and previous not in (signal.SIG_IGN, None):
        raise KeyboardInterrupt


def _exchange(a, b):
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False if unsupported."""
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    errno = ctypes.get_errno()
    if errno in (22, 38, 95):     # EINVAL, ENOSYS, EOPNOTSUPP: the file system cannot
        return False
    raise OSError(errno, os.strerror(errno), str(b))


def _mark(root):
    """The marker first: a temporary folder left by a killed run is then known to be ours."""
    with open(root / MARKER, "w", encoding="utf-8") as stream:
        stream.write(MARKER_TEXT)


def _write_tree(root, files, mask):
    os.chmod(root, 0o777 & ~mask)        # mkdtemp makes 0700; the set follows the umask
    for name, content in {**files, MARKER: MARKER_TEXT}.items():
        target = root / name
        if Path(name).is_absolute() or ".." in Path(name).parts:
            raise ValueError(f"output name outside the folder: {name}")
        target.parent.mkdir(parents=True, exist_ok=True)
        with open(target, "wb") as stream:   # created 0666 & ~umask
            if hasattr(content, "write_to"):   # written in pieces (results.json: io.results.JsonDocument)
                content.write_to(stream)
            else:
                stream.write(content.encode("utf-8") if isinstance(content, str) else content)
            stream.flush()
            os.fsync(stream.fileno())


def _remove_stale(parent, name):
    """Temporary folders of runs killed before they could clean up (only under the lock).

    Only a folder named exactly ``.NAME.<tempfile's 8 random characters>.new`` or ``.old``
    (compared as text: a name like ``*`` is no pattern) that holds the marker is ours.
    """
    head = f".{name}."
    for entry in os.scandir(parent):
        tail = entry.name[len(head):]
        if (entry.name.startswith(head) and len(tail) == 12 and tail[8:] in (".new", ".old")
                and set(tail[:8]) <= _TEMP_ALPHABET and entry.is_dir(follow_symlinks=False)
                and os.path.isfile(os.path.join(entry.path, MARKER))
                and not os.path.islink(os.path.join(entry.path, MARKER))):
            shutil.rmtree(entry.path, ignore_errors=True)


def write_all(folder, files):
    """Replace ``folder`` by exactly the set {relative name: content}, as one whole.

    Parameters
    ----------
    folder : str or pathlib.Path
    files : dict
        Relative name (``figures/x.png`` allowed) -> str, bytes, or an object whose
        ``write_to(binary_stream)`` writes the file (rendered while it is written, so a
        large file is never whole in memory; still into the temporary folder first).

    Returns
    -------
    list of pathlib.Path
        The paths written (inside ``folder``).

    Raises
    ------
    InputError
        When ``folder`` may not be replaced (see :func:`check_output_folder`).
    OutputError
        When writing fails (no space, no permission); the previous set is untouched.
    """
    from fcs_design.errors import Interrupted

    given = Path(folder)
    check_output_folder(given)
    folder = Path(os.path.realpath(given)) if given.is_symlink() else given    # the link stays; its target is replaced
    parent, name = folder.parent, folder.name
    mask = _umask()
    state = {"swapped": False}
    try:
        parent.mkdir(parents=True, exist_ok=True)
        with _locked(parent, name):
            check_output_folder(folder)          # again, now that no other run can change it
            _remove_stale(parent, name)
            staging = Path(tempfile.mkdtemp(prefix=f".{name}.", suffix=".new", dir=parent))
            try:
                _mark(staging)
                _write_tree(staging, files, mask)
                _swap(staging, folder, state)
            finally:
                shutil.rmtree(staging, ignore_errors=True)   # the old set after a swap, else the new one
    except OSError as exc:
        if state["swapped"]:      # only the old set's removal failed: the new set is in place
            return [given / n for n in files]
        raise OutputError(f"cannot write the output set in {given}: {exc.strerror or exc}; "
                          "the previous set is untouched") from None
    except KeyboardInterrupt:
        raise Interrupted(given, written=state["swapped"]) from None
    return [given / n for n in files]


def _swap(staging, folder, state):
    """Put ``staging`` at ``folder``; afterwards ``staging`` holds the old set (or nothing).

    SIGINT is held back during the renames; ``state["swapped"]`` says, for a Ctrl-C
    delivered right after, that the new set is in place.
    """
    with _no_interrupt():
        if not folder.exists():
            os.rename(staging, folder)
        elif not _exchange(staging, folder):
            old = staging.with_suffix(".old")
            os.rename(folder, old)
            os.rename(staging, folder)
            os.rename(old, staging)
        state["swapped"] = True
