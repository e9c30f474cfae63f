"""Files of the Python tools (ROS-free): the package's one atomic writer and its one bounded reader.

Maps, worlds and models are read by the C++ core (lifelong_nav._core); :func:`check_input` runs first on their paths,
so that a FIFO, a device or a huge file named as a map is refused with a message instead of blocking or flooding
the loader. What Python parses itself (Moving AI grids, training CSVs) is read with :func:`read_input`. Every file
the package writes goes through :func:`write_atomic`.
"""

import binascii
import os
import stat

MAX_INPUT_BYTES = 64 << 20  # the largest map, world, grid or CSV the tools read; the shipped ones are under 1 MiB


class FileError(ValueError):
    """A file that cannot be read or written; the message names the path and why."""


def _kind(mode):
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _open_input(path, what, error, limit):
    """A read-only descriptor of `path`, refused (`error` naming the path) unless it is a regular file <= limit bytes.

    O_NONBLOCK keeps open() from waiting for a FIFO's writer; the checks then look at what was opened, not at a
    name that could have been swapped in between.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise error("%s: cannot open %s (%s)" % (path, what, exc.strerror or exc))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error("%s: cannot read %s: %s, not a regular file" % (path, what, _kind(st.st_mode)))
        if st.st_size > limit:
            raise error("%s: %s of %d bytes is larger than the %d bytes allowed" % (path, what, st.st_size, limit))
    except BaseException:
        os.close(fd)
        raise
    return fd


def check_input(path, what="file", error=FileError, limit=MAX_INPUT_BYTES):
    """Raise `error` naming `path` unless it is a readable regular file of at most `limit` bytes."""
    os.close(_open_input(path, what, error, limit))


def read_input(path, what="file", error=FileError, limit=MAX_INPUT_BYTES):
    """The bytes of a regular file of at most `limit` bytes; `error` names the path otherwise."""
    fd = _open_input(path, what, error, limit)
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(limit + 1)
        except OSError as exc:
            raise error("%s: cannot read %s (%s)" % (path, what, exc.strerror or exc))
    if len(data) > limit:  # it grew after the check
        raise error("%s: %s is larger than the %d bytes allowed" % (path, what, limit))
    return data


def _same_file(a, b):
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def check_outputs(paths, inputs=()):
    """Refuse (FileError naming the path) outputs that cannot be written as files or would destroy something.

    Each output's folder must exist; the output itself may be missing or a regular file, never a folder, a device or
    a FIFO; no two outputs and no output and input may be the same file (`inputs`: paths the run reads).
    """
    paths = [str(p) for p in paths]
    for i, path in enumerate(paths):
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise FileError("%s: cannot write: %s %s" % (
                path, folder, "is not a folder" if os.path.exists(folder) else "does not exist"))
        if os.path.exists(path):
            mode = os.stat(path).st_mode
            if not stat.S_ISREG(mode):
                raise FileError("%s: cannot write: it is %s" % (path, _kind(mode)))
        for other in paths[:i]:
            if _same_file(path, other):
                raise FileError("%s: cannot write two outputs to the same file (also %s)" % (path, other))
        for source in inputs:
            if source and _same_file(path, str(source)):
                raise FileError("%s: cannot write: it is an input of this run (%s)" % (path, source))


def write_atomic(outputs, inputs=()):
    """Write every (path, content) of `outputs` atomically and together: each content first goes to a temporary file
    beside its target, and only when all are written are they renamed over their targets, so a failure (a bad path,
    no permission, a full disk, an exception while drawing) leaves every target as it was and no temporary behind.

    content: text (written as UTF-8), bytes, or a callable that writes to a binary file object (a matplotlib
    figure: ``lambda f: fig.savefig(f, format="png")``). `inputs`: paths the outputs must not overwrite
    (check_outputs). Raises FileError naming the path.
    """
    outputs = [(str(path), content) for path, content in outputs]
    check_outputs([p for p, _ in outputs], inputs)
    temps = []
    try:
        for path, content in outputs:
            folder, base = os.path.split(os.path.abspath(path))
            tmp = os.path.join(folder, ".%s.%s.tmp" % (base, binascii.hexlify(os.urandom(6)).decode()))
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # the mode a plain open() gives
            except OSError as exc:
                raise FileError("%s: cannot write (%s)" % (path, exc.strerror or exc))
            temps.append((tmp, path))
            try:
                with os.fdopen(fd, "wb") as f:
                    if callable(content):
                        content(f)
                    else:
                        f.write(content.encode("utf-8") if isinstance(content, str) else content)
            except OSError as exc:
                raise FileError("%s: cannot write (%s)" % (path, exc.strerror or exc))
        for tmp, path in temps:
            try:
                os.replace(tmp, path)
            except OSError as exc:
                raise FileError("%s: cannot write (%s)" % (path, exc.strerror or exc))
    finally:
        for tmp, _ in temps:
            if os.path.lexists(tmp):
                os.unlink(tmp)
