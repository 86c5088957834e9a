"""The one numba decorator of the compiled core.

``cache=True`` makes a second process start from machine code on disk. ``fastmath`` stays off: it
lets LLVM assume no NaN, which would silently remove the kernel's finiteness checks. With
``NUMBA_DISABLE_JIT=1`` the same functions run as plain Python, for debugging.

Plug-in pieces of one kind (error transforms, reaching laws, references, disturbances) share one
signature and are chosen by a small integer code through one dispatch function per kind. numba cannot
cache a kernel that holds other compiled functions as values (their identity changes per process),
so the composition is by code: one compiled, cached kernel serves every configuration, and a batch
may mix controllers.
"""

from numba import njit

jit = njit(cache=True, fastmath=False, error_model="numpy")
"""Decorator for the scalar pieces of the core (plant, controller, observer, integrator)."""
