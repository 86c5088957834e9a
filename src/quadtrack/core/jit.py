"""The numba decorators of the compiled core.

Only the kernels are cached (``cache=True``): a second process starts from its machine code on
disk. The pieces it calls (plant, controller, observer, integrator) are compiled into it, inlined
(``forceinline``), which lets LLVM keep their arrays' reference counts and temporaries out of the
step. They are not cached themselves: numba caches machine code, and a piece loaded from the cache
can only be called, not inlined, by a kernel being compiled. Called from Python (tests,
configuration checks), a piece compiles on its first call in each process.

numba counts references to the arrays a function receives or makes (an atomic add and a call each) and
LLVM's pruning pass removes the pairs it can prove redundant. A piece of the step must leave none: an
array whose last use sits in a branch (an ``if``, a short-circuit ``and`` / ``or``, a loop left by
``break``) keeps its pair, and a pair kept inside a piece keeps every pair around it. So an array a
branch reads is used again after it (``alive``), or the branch decides over scalars (or with
``&`` / ``|``).
tests/test_refcounts.py checks every unit of a kernel step.

``fastmath`` stays off: it lets LLVM assume no NaN, which would silently remove the kernel's
finiteness checks. With ``NUMBA_DISABLE_JIT=1`` the same functions run as plain Python, for debugging.

Plug-in pieces of one kind (error transforms, reaching laws, references, disturbances) share one
signature and are chosen by a small integer code through one dispatch function per kind. numba cannot
cache a kernel that holds other compiled functions as values (their identity changes per process),
so the composition is by code: one compiled, cached kernel serves every configuration, and a batch
may mix controllers.
"""

import hashlib
from pathlib import Path

from numba import njit

jit = njit(cache=False, fastmath=False, error_model="numpy", forceinline=True)
"""Decorator for the scalar pieces of the core (plant, controller, observer, integrator)."""

kernel_jit = njit(cache=True, fastmath=False, error_model="numpy", nogil=True)
"""Decorator for the kernels (one per controller): cached, releasing the GIL, so that Python threads fly
a batch's chunks in parallel (``simulation/kernel.run_batch``)."""

cached_jit = njit(cache=True, fastmath=False, error_model="numpy")
"""Decorator for the few entry points Python calls outside a run (the reference at t = 0 for the
configuration check): cached like the kernel, so a command does not compile them in every process."""


@jit
def alive(value, *arrays):
    """``value``, after a last use of ``arrays`` that is no branch's: a function of the step whose arrays a
    branch reads returns ``alive(result, those arrays)``, so that numba's pruning removes their
    reference counting. It compiles to nothing."""
    return value


def compiled_sources() -> dict:
    """The sources compiled into the kernel, path relative to the package -> bytes: every module of the
    package (all its layers, not only core/) with compiled functions, the layout, and piece.py, which
    writes the dispatch functions."""
    package = Path(__file__).resolve().parents[1]
    sources = {}
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if path.name in ("jit.py", "layout.py", "piece.py") or any(
            d in text for d in (b"@jit", b"kernel_jit", b"@cached_jit")
        ):
            sources[path.relative_to(package).as_posix()] = text
    return sources


def core_digest() -> str:
    """SHA-256 of ``compiled_sources``. numba keys its cache by the cached function's own file, and the
    pieces are compiled into the kernel, so an edit to a piece must reach the key too: it does through the
    kernel's closure (numba hashes a cached function's closure into its key)."""
    digest = hashlib.sha256()
    for name, text in compiled_sources().items():
        digest.update(name.encode() + b"\0" + text)
    return digest.hexdigest()
