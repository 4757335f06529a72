"""The plugin's build (native/__init__.py): from scratch into an empty cache, cached after, and a
fallback when the cache folder cannot be made."""

from hlpm_lammps import native


def test_builds_into_an_empty_cache_then_reuses_it(tmp_path, monkeypatch):
    monkeypatch.setenv("HLPM_CACHE", str(tmp_path / "cache"))
    first = native.plugin_path()
    assert first.is_file() and first.stat().st_size > 10000 and tmp_path in first.parents
    mtime = first.stat().st_mtime_ns
    assert native.plugin_path() == first and first.stat().st_mtime_ns == mtime  # not rebuilt


def test_unusable_cache_falls_back_to_the_temporary_folder(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    monkeypatch.setenv("HLPM_CACHE", str(blocker / "cache"))  # under a file: cannot be made
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # re-read TMPDIR
    path = native.plugin_path()
    assert path.is_file() and (tmp_path / "tmp") in path.parents
