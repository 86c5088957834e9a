"""The vehicle: rigid-body dynamics, rotor allocation and the thrust/attitude extraction."""
