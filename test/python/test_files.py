"""The package's one atomic writer and its bounded, regular-file-only reader (src/lifelong_nav/files.py)."""

import os
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav.files import FileError, check_input, read_input, write_atomic  # noqa: E402


def test_writes_text_bytes_and_callables_together(tmp_path):
    a, b, c = tmp_path / "a.yaml", tmp_path / "b.bin", tmp_path / "c.png"
    write_atomic([(str(a), "ä\n"), (str(b), b"\x00\x01"), (c, lambda f: f.write(b"png"))])
    assert a.read_text(encoding="utf-8") == "ä\n" and b.read_bytes() == b"\x00\x01" and c.read_bytes() == b"png"
    umask = os.umask(0)
    os.umask(umask)
    assert (a.stat().st_mode & 0o777) == 0o666 & ~umask  # the mode a plain open() gives, not mkstemp's 0600


def test_a_failure_leaves_every_target_untouched_and_no_temporary(tmp_path):
    a = tmp_path / "a.yaml"
    a.write_text("old a\n")

    def boom(f):
        f.write(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(FileError, match="b.png: cannot write .No space left"):
        write_atomic([(str(a), "new a\n"), (str(tmp_path / "b.png"), boom)])
    assert a.read_text() == "old a\n"
    assert sorted(os.listdir(tmp_path)) == ["a.yaml"]
    write_atomic([(str(a), "new a\n"), (str(tmp_path / "b.yaml"), "b\n")])
    assert a.read_text() == "new a\n" and (tmp_path / "b.yaml").read_text() == "b\n"


@pytest.mark.parametrize("case", ["missing folder", "folder is a file", "target is a folder", "target is a FIFO",
                                  "two outputs one file", "output is an input", "output is a link to an input"])
def test_bad_outputs_are_refused_before_anything_is_written(tmp_path, case):
    keep = tmp_path / "keep.yaml"
    keep.write_text("keep\n")
    (tmp_path / "file").write_text("x")
    (tmp_path / "dir").mkdir()
    os.mkfifo(str(tmp_path / "fifo"))
    os.symlink(str(keep), str(tmp_path / "link.yaml"))
    target, inputs, words = {
        "missing folder": (tmp_path / "no" / "x.yaml", [], "does not exist"),
        "folder is a file": (tmp_path / "file" / "x.yaml", [], "is not a folder"),
        "target is a folder": (tmp_path / "dir", [], "it is a folder"),
        "target is a FIFO": (tmp_path / "fifo", [], "it is a FIFO"),
        "two outputs one file": (keep, [], "same file"),
        "output is an input": (keep, [str(keep)], "input of this run"),
        "output is a link to an input": (tmp_path / "link.yaml", [str(keep)], "input of this run"),
    }[case]
    before = sorted(os.listdir(tmp_path))
    outputs = [(str(tmp_path / "first.yaml"), "first\n"), (str(target), "new\n")]
    if case == "two outputs one file":
        outputs.append((str(tmp_path / "link.yaml"), "again\n"))
    with pytest.raises(FileError) as err:
        write_atomic(outputs, inputs)
    assert words in str(err.value) and "\n" not in str(err.value)
    assert sorted(os.listdir(tmp_path)) == before and keep.read_text() == "keep\n"


def test_reader_refuses_what_is_not_a_bounded_regular_file(tmp_path):
    f = tmp_path / "f.csv"
    f.write_bytes(b"x" * 10)
    assert read_input(str(f)) == b"x" * 10
    check_input(str(f), limit=10)
    with pytest.raises(FileError, match="f.csv: .*10 bytes is larger than the 9"):
        read_input(str(f), "CSV file", limit=9)
    os.mkfifo(str(tmp_path / "fifo"))  # no writer: a blocking open would hang here
    with pytest.raises(FileError, match="fifo: cannot read grid file: a FIFO, not a regular file"):
        read_input(str(tmp_path / "fifo"), "grid file")
    with pytest.raises(FileError, match="/dev/zero: .*a character device"):
        check_input("/dev/zero")
    with pytest.raises(FileError, match="a folder"):
        check_input(str(tmp_path))
    with pytest.raises(FileError, match="nope: cannot open file"):
        check_input(str(tmp_path / "nope"))

    class Custom(ValueError):
        pass

    with pytest.raises(Custom):
        check_input(str(tmp_path / "nope"), error=Custom)
