"""The rigid-body plant's state slots (``model/rigid_body.py`` and its pieces ``rotors.py``, ``wind.py``):
its own part of a plant's state array (``plants.N_PLANT_STATE``)."""

# --- rigid-body plant's state (model/rigid_body.py): the integrated part first, then the held parts ----
PS_POS, PS_VEL, PS_QUAT, PS_OMEGA = 0, 3, 6, 10  # world position, world velocity, unit quaternion (w, x, y, z)
# body -> world, body rates
N_RIGID = PS_OMEGA + 3  # the slots RK4 integrates
PS_ROTOR = N_RIGID  # rotor speeds (rad/s)
PS_ROTOR_TARGET = PS_ROTOR + 4  # the speeds the rotors are commanded over the current period
PS_GUST = PS_ROTOR_TARGET + 4  # Dryden filter states: two per world axis (model/wind.py)
PS_WIND = PS_GUST + 6  # the wind velocity held over the current period (world, m/s)
PS_PSI = PS_WIND + 3  # the unwrapped yaw of the last measurement
N_PS = PS_PSI + 1
"""Length of its state."""
