"""Shared test settings: a fixed hypothesis budget for CI (see docs/bad-inputs.md)."""

from hypothesis import settings

# deadline=None: the first example of a test pays numba's compile or cache load.
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("ci")
