"""Output paths and value rules shared by the CLI flags and the node parameters
(pkm_ros.core.config): checked before a run, one-line messages, nothing created on disk."""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

import pytest

from pkm_ros.core.config import (
    InvalidValueError,
    check_new_directory,
    check_output_file,
    check_plot_file,
    checked_number,
    make_parents,
    named,
    one_of,
    remove_empty,
)
from pkm_ros.core.errors import ConfigError


def listing(root: Path) -> list[str]:
    """Every path below ``root``, sorted."""
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize(("relative", "message"), [
    ("a_file/m.json", "a_file is not a directory"),
    ("a_file/deeper/m.json", "a_file is not a directory"),
    ("m.txt", "expected a .json file, got .*m.txt"),
    ("folder", "expected a .json file"),
    ("folder.json", "folder.json is a directory"),
])
def test_bad_json_outputs_are_refused_without_creating_anything(tmp_path: Path, relative: str,
                                                                message: str) -> None:
    """An output under a file, with the wrong suffix or naming a directory is refused, and the
    check creates nothing."""
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder.json").mkdir()
    before = listing(tmp_path)
    with pytest.raises(InvalidValueError, match=message):
        check_output_file(tmp_path / relative, (".json",))
    assert listing(tmp_path) == before


def test_unwritable_places_are_refused() -> None:
    """/sys (no new files, even for root) is refused naming the folder."""
    with pytest.raises(InvalidValueError, match="/sys does not take new files"):
        check_output_file("/sys/m.json", (".json",))
    with pytest.raises(InvalidValueError, match="/sys does not take new files"):
        check_new_directory("/sys/bag")


def test_read_only_file_system_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                          ) -> None:
    """A folder on a read-only file system (EROFS when a file is created) is refused."""
    def read_only(*args: object, **kwargs: object) -> None:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(tempfile, "TemporaryFile", read_only)
    with pytest.raises(InvalidValueError, match="Read-only file system"):
        check_output_file(tmp_path / "new" / "m.json", (".json",))


def test_plot_suffix_is_one_matplotlib_writes(tmp_path: Path) -> None:
    """``.png``, ``.pdf`` and ``.svg`` pass; ``.xyz`` is refused listing the formats."""
    for suffix in (".png", ".pdf", ".svg"):
        assert check_plot_file(tmp_path / f"p{suffix}") == tmp_path / f"p{suffix}"
    with pytest.raises(InvalidValueError, match=r"matplotlib writes \(.*\.png.*\), got .*p\.xyz"):
        check_plot_file(tmp_path / "p.xyz")


def test_new_directory_must_not_exist_and_missing_parents_are_fine(tmp_path: Path) -> None:
    """A bag directory that exists is refused; one whose parents are missing passes, and the
    check creates none of them."""
    (tmp_path / "bag").mkdir()
    with pytest.raises(InvalidValueError, match="already exists"):
        check_new_directory(tmp_path / "bag")
    assert check_new_directory(tmp_path / "a" / "b" / "bag") == tmp_path / "a" / "b" / "bag"
    assert listing(tmp_path) == ["bag"]


def test_parents_made_for_a_command_are_removed_if_left_empty(tmp_path: Path) -> None:
    """The folders made for outputs are listed deepest first and removed again if empty."""
    created = make_parents([tmp_path / "a" / "b" / "m.json", None])
    assert created == [tmp_path / "a" / "b", tmp_path / "a"]
    remove_empty(created)
    assert listing(tmp_path) == []


def test_one_rule_named_by_each_entry_point() -> None:
    """A rule's message is named the CLI way (flag) or the node way (parameter)."""
    with pytest.raises(InvalidValueError) as raised:
        checked_number(-3, integer=True, minimum=0)
    assert str(raised.value.named("--delay")) == "--delay: must be >= 0, got -3"
    assert str(raised.value.parameter("plant", "command_delay_steps")) == \
        "plant: parameter 'command_delay_steps' must be >= 0, got -3"
    with pytest.raises(ConfigError, match=r"^--storage: expected one of mcap, sqlite3, got 'x'$"):
        named("--storage", one_of, "x", ("mcap", "sqlite3"))
    for value, message in (("fast", "expected a number, got 'fast'"), (True, "expected a number"),
                           (float("inf"), "must be finite")):
        with pytest.raises(InvalidValueError, match=message):
            checked_number(value)
