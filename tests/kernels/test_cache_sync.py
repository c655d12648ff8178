"""The kernels' numba cache is dropped when any kernel source changes (numba keys a cached
function on its own file only; a cross-file callee would otherwise stay stale)."""

from __future__ import annotations

from uqrotor import kernels


def test_stamp_matches_the_current_sources():
    directory = kernels.cache_directory()
    assert directory is not None
    stamp = directory / "uqrotor-kernels.stamp"
    assert stamp.read_text().strip() == kernels.sources_digest()


def test_cache_files_are_removed_when_the_sources_differ(tmp_path):
    (tmp_path / "reynolds.film_force-1.py311.nbi").write_text("index")
    (tmp_path / "reynolds.film_force-1.py311.1.nbc").write_text("code")
    (tmp_path / "other.txt").write_text("kept")
    (tmp_path / "uqrotor-kernels.stamp").write_text("0123456789abcdef\n")  # other sources
    assert kernels.sync_cache(tmp_path) is True
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.txt", "uqrotor-kernels.stamp"]
    assert (tmp_path / "uqrotor-kernels.stamp").read_text().strip() == kernels.sources_digest()
    # same sources now: nothing to remove, files compiled since are kept
    (tmp_path / "jfo.jfo_film_force-1.py311.nbi").write_text("index")
    assert kernels.sync_cache(tmp_path) is False
    assert (tmp_path / "jfo.jfo_film_force-1.py311.nbi").exists()
