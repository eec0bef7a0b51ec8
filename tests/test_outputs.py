"""interfaces/outputs.py: every output checked before the work, written atomically, never
overwritten silently, and kept when the last write fails."""

import errno
import os
from pathlib import Path

import pytest

from flapdyn.errors import InputError
from flapdyn.interfaces.outputs import prepare_folder, prepare_output, write_output
from unwritable import unwritable_folder


@pytest.mark.parametrize("name, flag, suffixes, text", [
    ("run.txt", "--out", (".nc",), "--out = '{tmp}/run.txt': the file name must end in .nc"),
    ("missing/run.nc", "--out", (".nc",), "--out = '{tmp}/missing/run.nc': the folder '{tmp}/missing' does not exist"),
    ("a_folder", "--plot", (), "--plot = '{tmp}/a_folder': is a folder; give a file name"),
    ("old.png", "--plot", (".png", ".pdf"), "--plot = '{tmp}/old.png': exists; pass --overwrite to replace it, or "
                                            "choose another name"),
])
def test_refused_before_the_work(tmp_path, name, flag, suffixes, text):
    (tmp_path / "a_folder").mkdir()
    (tmp_path / "old.png").write_bytes(b"old")
    with pytest.raises(InputError) as err:
        prepare_output(tmp_path / name, flag, suffixes)
    assert str(err.value) == text.replace("{tmp}", str(tmp_path))
    assert (tmp_path / "old.png").read_bytes() == b"old"


def test_an_unwritable_folder_is_refused_up_front():
    folder = unwritable_folder()
    with pytest.raises(InputError) as err:
        prepare_output(folder / "run.png", "--plot", (".png",))
    assert str(err.value).startswith(f"--plot = '{folder}/run.png': cannot be written: the folder '{folder}' is not "
                                     "writable (")
    with pytest.raises(InputError, match="is not writable"):
        prepare_folder(folder / "study", "--out")
    assert not (folder / "study").exists()


def test_overwrite_replaces_atomically_and_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "run.nc"
    target.write_text("old")
    prepared = prepare_output(target, "--out", (".nc",), overwrite=True)
    seen = []

    def write(tmp):
        seen.append(tmp)
        assert target.read_text() == "old"          # the old file stays whole until the rename
        Path(tmp).write_text("new")
    assert write_output(prepared, write, "--out") == target
    assert target.read_text() == "new" and seen[0].parent == tmp_path and seen[0].suffix == ".nc"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_a_failed_write_after_the_work_keeps_the_result_and_says_where(tmp_path, monkeypatch):
    target = prepare_output(tmp_path / "run.png", "--plot", (".png",))

    def full_disk(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(os, "replace", full_disk)
    with pytest.raises(InputError) as err:
        write_output(target, lambda tmp: Path(tmp).write_bytes(b"figure"), "--plot")
    text = str(err.value)
    assert text.startswith(f"--plot = '{target}': could not be written (No space left on device); the result is kept "
                           "in ")
    kept = Path(text.rsplit(" in ", 1)[1])
    assert kept.name == "run.png" and kept.read_bytes() == b"figure"
    assert not target.exists() and list(tmp_path.iterdir()) == []        # no half-written file left
    kept.unlink()
    kept.parent.rmdir()


def test_prepare_folder_creates_missing_parents_only_when_asked(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        prepare_folder(tmp_path / "a" / "b", "--out")
    assert prepare_folder(tmp_path / "a" / "b", "--out", parents=True).is_dir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="exists and is not a folder"):
        prepare_folder(tmp_path / "file", "--out")
    assert not prepare_folder(tmp_path / "c", "--out", create=False).exists()


def test_a_failed_html_report_write_is_one_line_and_the_report_is_kept(tmp_path, monkeypatch, capsys):
    """`--html` follows the same policy: the report goes to a temporary folder, exit code 2."""
    from flapdyn.interfaces.cli import main

    target = tmp_path / "report.html"

    def full_disk(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(os, "replace", full_disk)
    code = main(["analyze", "--no-floquet", "--html", str(target)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith(f"flapdyn: error: --html = '{target}': could not be written (No space left on device); "
                          "the result is kept in ")
    kept = Path(err.strip().rsplit(" in ", 1)[1])
    assert kept.name == "report.html" and kept.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert list(tmp_path.iterdir()) == []
    kept.unlink()
    kept.parent.rmdir()
