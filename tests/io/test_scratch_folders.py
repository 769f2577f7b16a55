"""A one-job study's leftover scratch folders are found by their exact name (prefix and mkdtemp's
suffix), never by a prefix glob that would take another study's."""

import tempfile

from cradle.io.datasets import scratch_prefix, stale_scratch_folders


def test_only_this_studys_scratch_folders_are_found(tmp_path):
    mine = tempfile.mkdtemp(prefix=scratch_prefix("tb"), dir=tmp_path)
    # study "tb-parts-x" makes ".tb-parts-x-parts-XXXXXXXX", which the glob ".tb-parts-*" matches
    other = tempfile.mkdtemp(prefix=scratch_prefix("tb-parts-x"), dir=tmp_path)
    also_other = tempfile.mkdtemp(prefix=scratch_prefix("tb-parts-abcdefgh"), dir=tmp_path)
    (tmp_path / ".tb-parts-abcdefgh.nc").write_text("a file, not a scratch folder")
    (tmp_path / ".tb-parts-abc").mkdir()  # not mkdtemp's 8-character suffix
    assert sorted(tmp_path.glob(".tb-parts-*")) != [tmp_path / mine.rsplit("/", 1)[1]]  # the old glob
    assert stale_scratch_folders(tmp_path, "tb") == [mine]
    assert stale_scratch_folders(tmp_path, "tb-parts-x") == [other]
    assert stale_scratch_folders(tmp_path, "tb-parts-abcdefgh") == [also_other]


def test_no_folder_no_scratch(tmp_path):
    assert stale_scratch_folders(tmp_path / "missing", "tb") == []
