"""JAX configuration for the mechanics layer, set once on import.

* float64 everywhere;
* a persistent compilation cache (``~/.cache/curvefold/jax``, or ``$CURVEFOLD_JAX_CACHE``; ``0`` turns it off)
  unless the user configured one: the element kernels take seconds to compile and are the same in every run.
"""

import os

import jax

jax.config.update("jax_enable_x64", True)

_cache = os.environ.get(
    "CURVEFOLD_JAX_CACHE", os.path.join(os.path.expanduser("~"), ".cache", "curvefold", "jax")
)
if _cache != "0" and not jax.config.jax_compilation_cache_dir:
    jax.config.update("jax_compilation_cache_dir", _cache)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)
