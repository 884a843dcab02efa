"""The numba cache guard (``hybrid_uwx._cache_guard``): a change in any module that
defines numba functions deletes every cache file of the package, so a kernel that
inlines a function from another file never runs stale machine code; a change elsewhere,
or no change, keeps them."""
from hybrid_uwx import _cache_guard


def test_a_kernel_source_change_drops_every_cache_file(tmp_path, monkeypatch):
    package = tmp_path / "pkg"
    (package / "sub" / "__pycache__").mkdir(parents=True)
    (package / "__pycache__").mkdir()
    kernel = package / "sub" / "kernels.py"
    kernel.write_text("from numba import njit\n")
    plain = package / "driver.py"
    plain.write_text("x = 1\n")
    monkeypatch.setattr(_cache_guard, "_PACKAGE", package)
    caches = [package / "sub" / "__pycache__" / "k.nbi", package / "__pycache__" / "c.nbc"]

    def fill():
        for path in caches:
            path.write_text("")

    _cache_guard.check()           # first import: stamps the hash
    fill()
    _cache_guard.check()           # unchanged: kept
    assert all(p.exists() for p in caches)
    plain.write_text("x = 2\n")    # not a kernel source: kept
    _cache_guard.check()
    assert all(p.exists() for p in caches)
    kernel.write_text("from numba import njit\n# edited\n")
    _cache_guard.check()           # a kernel source changed: every cache file goes
    assert not any(p.exists() for p in caches)
