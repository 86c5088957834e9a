"""The compiled simulation: integrator, the kernel composed per configuration, and the run API."""
