"""Input files: regular files only, refused at once otherwise.

Every path ltlsym reads (spec files, map YAML and images, ``--resume``
files, waypoint files) goes through :func:`open_regular` or
:func:`read_regular`: the file is opened without blocking (a FIFO with no
writer would otherwise hang the open for ever), then refused unless it is a
regular file: a directory, a FIFO, a device, a socket, a symbolic link loop
or a dangling link is an :class:`UnreadableFile` (an ``InputError``, exit 2)
naming the path and what it is.
"""

from __future__ import annotations

import errno
import os
import stat
from typing import BinaryIO

from .errors import InputError
from .limits import format_size

_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)


class UnreadableFile(InputError):
    """A path that is not a readable regular file: ``file: reason``."""

    def __init__(self, file: str, reason: str):
        self.file, self.reason = file, reason
        super().__init__(f"{file}: {reason}")


def file_kind(mode: int) -> str:
    """``a named pipe (FIFO)``, ``a character device``, ...: what a non-regular
    file is, from its ``st_mode``."""
    kinds = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
             (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
             (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link"))
    return next((kind for test, kind in kinds if test(mode)), "not a file")


def refusal(path, err: OSError, noun: str) -> str:
    """Why ``path`` cannot be opened, from the ``OSError`` of its open."""
    if err.errno == errno.ELOOP:
        return "is a symbolic link loop (too many levels of symbolic links)"
    if err.errno == errno.ENOENT:
        if os.path.islink(path):
            return f"is a dangling symbolic link (to {os.readlink(path)})"
        return "no such file"
    if err.errno == errno.EISDIR:
        return f"is a directory, not a {noun} file"
    return f"cannot read: {err.strerror or err}"


def not_regular(mode: int, noun: str) -> str | None:
    """Why a file of ``st_mode`` ``mode`` is refused, or ``None`` (regular)."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return f"is a directory, not a {noun} file"
    return f"is {file_kind(mode)}, not a regular file: a {noun} is read from a file"


def open_regular(path, noun: str = "spec") -> BinaryIO:
    """``path`` opened for reading in binary, if it is a regular file; else
    :class:`UnreadableFile` (``noun`` names what the file should hold, as in
    "a map image is read from a file"). Never blocks."""
    try:
        fd = os.open(path, _FLAGS)
    except OSError as err:
        raise UnreadableFile(str(path), refusal(path, err, noun)) from None
    try:
        why = not_regular(os.fstat(fd).st_mode, noun)
    except OSError as err:
        os.close(fd)
        raise UnreadableFile(str(path), refusal(path, err, noun)) from None
    if why is not None:
        os.close(fd)
        raise UnreadableFile(str(path), why)
    return os.fdopen(fd, "rb")


def read_regular(path, noun: str = "spec", cap: int | None = None) -> bytes:
    """The bytes of regular file ``path`` (see :func:`open_regular`), refused
    unread when it is larger than ``cap`` bytes."""
    with open_regular(path, noun) as fh:
        try:
            size = os.fstat(fh.fileno()).st_size
            data = b"" if cap is not None and size > cap else \
                fh.read(-1 if cap is None else cap + 1)
        except OSError as err:
            raise UnreadableFile(str(path), refusal(path, err, noun)) from None
    if cap is not None and (size > cap or len(data) > cap):
        raise UnreadableFile(str(path), f"is larger than the cap of "
                             f"{format_size(cap)} for a {noun} file")
    return data


def check_readable(path, noun: str = "spec") -> None:
    """Raise :class:`UnreadableFile` unless ``path`` is a regular file that opens."""
    open_regular(path, noun).close()
