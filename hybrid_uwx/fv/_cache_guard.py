"""Invalidate numba's on-disk cache of the FV kernels when a source they inline changes.

numba's ``cache=True`` keys a cached kernel on its own file only; a change in a callee defined
in another file (the EOS dispatch in ``hybrid_uwx/eos``, the flux functions in ``fv/flux.py``)
is not detected and the stale machine code would keep running (numba documentation, "Cache
invalidation").  We hash those sources and drop this package's cache files when the hash moves.
"""
import hashlib
import pathlib

_PACKAGE = pathlib.Path(__file__).resolve().parent
# files whose njit functions are called from kernels defined in other files
_CALLEES = ["flux.py", "eos_bridge.py", "kernels.py", "fast_sweep.py", "boundary.py"]


def source_hash():
    """SHA-256 of the EOS sources and of the FV callee modules."""
    digest = hashlib.sha256()
    paths = sorted((_PACKAGE.parent / "eos").glob("*.py")) + [_PACKAGE / n for n in _CALLEES]
    for path in paths:
        if path.exists():
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def check():
    """Delete ``fv/__pycache__/*.nbi|*.nbc`` if the inlined sources changed since last run."""
    cache = _PACKAGE / "__pycache__"
    stamp = cache / "fv_kernel_sources.sha256"
    current = source_hash()
    try:
        if stamp.exists() and stamp.read_text() == current:
            return
        for path in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            path.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(current)
    except OSError:
        pass  # read-only install: numba then caches elsewhere or not at all
