"""quadtrack: robust quadrotor trajectory-tracking control, reproducible and compiled."""

__version__ = "0.1.0"
