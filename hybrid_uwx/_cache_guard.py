"""Invalidate numba's on-disk caches when any compiled kernel's source changes.

numba's ``cache=True`` keys a cached function on its own file only; a change in a callee
defined in another file (the EOS dispatch of ``eos/core.py`` inlined into the SPH and FV
loops, the kernel of ``sph/kernels.py``, the flux functions of ``fv/flux.py``) is not
detected, and the stale machine code would keep running (numba documentation, "Cache
invalidation").  At import the package hashes the source of every module that defines
numba functions; when the hash differs from the one stamped at the last import, every
``*.nbi``/``*.nbc`` file of the package is deleted, so the kernels compile afresh.
"""
import hashlib
import pathlib

_PACKAGE = pathlib.Path(__file__).resolve().parent
_STAMP = "numba_kernel_sources.sha256"


def kernel_sources():
    """The package's modules that define numba functions, in a fixed order."""
    return [p for p in sorted(_PACKAGE.rglob("*.py")) if b"numba" in p.read_bytes()]


def source_hash():
    """SHA-256 over the names and bytes of ``kernel_sources()``."""
    digest = hashlib.sha256()
    for path in kernel_sources():
        digest.update(str(path.relative_to(_PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def check():
    """Delete every numba cache file of the package if a kernel source changed."""
    stamp = _PACKAGE / "__pycache__" / _STAMP
    try:
        current = source_hash()
        if stamp.exists() and stamp.read_text() == current:
            return
        for path in list(_PACKAGE.rglob("*.nbi")) + list(_PACKAGE.rglob("*.nbc")):
            path.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(current)
    except OSError:
        pass  # a read-only install: numba then caches elsewhere or not at all
