import os

import matplotlib

matplotlib.use("Agg")
def _kernel_sources_hash() -> str:
    """A hash of the numba kernels' sources: numba checks a cached function against its
    own file only, so a caller (driver.run_steps) cached before a callee's file changed
    (forces.py, say) would run the old callee; a cache folder per version of the sources
    cannot be stale."""
    import hashlib

    root = os.path.join(os.path.dirname(__file__), "..", "src", "hislo", "dem", "backends")
    h = hashlib.sha1()
    for sub, _dirs, files in sorted(os.walk(root)):
        if "__pycache__" in sub:
            continue
        for name in sorted(files):
            if name.endswith(".py"):
                with open(os.path.join(sub, name), "rb") as f:
                    h.update(name.encode() + f.read())
    return h.hexdigest()[:12]


os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(os.path.dirname(__file__), "..",
                                                      ".numba_cache", _kernel_sources_hash()))
