"""The four Crazyflies of drone-models 0.1.0 (``drone_models/data/params.toml``), identified from flight
data, as vehicle presets: written by ``tools/dronemodels_vehicles.py`` (``adapters.dronemodels.vehicle_record``
gives the mapping; docs/vehicles.md states it and what it leaves out). Do not edit by hand."""

CF2X_L250 = {
    "mass": 0.0319,
    "ix": 1.68e-05,
    "iy": 1.68e-05,
    "iz": 2.98e-05,
    "arm": 0.04600436718399679,
    "rotors": {
        "k_eta": 1.9829410550123325e-08,
        "k_m": 1.3984928255721225e-10,
        "speed_min": 803.9852641979063,
        "speed_max": 2460.0034759348223,
        "tau_m": 0.12027516836852549,
    },
    "aero": {
        "c_d": (0.0, 0.0, 0.0),
        "k_d": 1.8524161068820673e-06,
        "k_z": 1.6080661179528703e-06,
        "k_flap": 0.0,
        "k_h": 0.0,
    },
}

CF2X_P250 = {
    "mass": 0.0318,
    "ix": 1.68e-05,
    "iy": 1.68e-05,
    "iz": 2.98e-05,
    "arm": 0.04600436718399679,
    "rotors": {
        "k_eta": 1.3222428838334031e-08,
        "k_m": 9.275922809480483e-11,
        "speed_min": 984.5717532158279,
        "speed_max": 3012.555133873667,
        "tau_m": 0.10712181480220279,
    },
    "aero": {
        "c_d": (0.0, 0.0, 0.0),
        "k_d": 1.3911954449046436e-06,
        "k_z": 1.726742830983582e-06,
        "k_flap": 0.0,
        "k_h": 0.0,
    },
}

CF2X_T350 = {
    "mass": 0.0379,
    "ix": 1.68e-05,
    "iy": 1.68e-05,
    "iz": 2.98e-05,
    "arm": 0.04600436718399679,
    "rotors": {
        "k_eta": 2.337831734048727e-08,
        "k_m": 1.2423215243579087e-10,
        "speed_min": 906.8636533173988,
        "speed_max": 2774.7868508328843,
        "tau_m": 0.07753291194722754,
    },
    "aero": {
        "c_d": (0.0, 0.0, 0.0),
        "k_d": 1.9517608794647972e-06,
        "k_z": 2.7478820028678485e-06,
        "k_flap": 0.0,
        "k_h": 0.0,
    },
}

CF21B_500 = {
    "mass": 0.04338,
    "ix": 2.65e-05,
    "iy": 2.65e-05,
    "iz": 4.9e-05,
    "arm": 0.049999520497700775,
    "rotors": {
        "k_eta": 3.8392767507721025e-08,
        "k_m": 2.346935837394918e-10,
        "speed_min": 745.9378706298052,
        "speed_max": 2282.392272962158,
        "tau_m": 0.05949877121673513,
    },
    "aero": {
        "c_d": (0.0, 0.0, 0.0),
        "k_d": 3.2276377883831783e-06,
        "k_z": 3.543878749172663e-06,
        "k_flap": 0.0,
        "k_h": 0.0,
    },
}

IDENTIFIED = {"cf2x_L250": CF2X_L250, "cf2x_P250": CF2X_P250, "cf2x_T350": CF2X_T350, "cf21B_500": CF21B_500}
"""The presets by drone-models' names."""
