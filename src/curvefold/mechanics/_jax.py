"""JAX configuration for the mechanics layer, set once on import.

* float64 everywhere;
* a persistent compilation cache (``~/.cache/curvefold/jax``, or ``$CURVEFOLD_JAX_CACHE``; ``0`` turns it off)
  unless the user configured one: the element kernels take seconds to compile and are the same in every run.
  Every compiled function is kept, however quick its compilation: a run compiles some thirty small ones (the
  rigid-body maps, probes), 3–4 s together, that are the same in every run of a mesh; an entry is a few kB.
"""

import os

import jax

jax.config.update("jax_enable_x64", True)

_cache = os.environ.get(
    "CURVEFOLD_JAX_CACHE", os.path.join(os.path.expanduser("~"), ".cache", "curvefold", "jax")
)
if _cache != "0" and not jax.config.jax_compilation_cache_dir:
    jax.config.update("jax_compilation_cache_dir", _cache)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
