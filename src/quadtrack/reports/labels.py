"""Display names of the controllers: one for every preset (``control.presets.PRESETS``), shared by the
figures, the report and the tables, so a controller is called the same everywhere.

The seed's methods keep the seed's names (the proposed controller, EERL, IFPRRL); the other bases their
usual abbreviations; a variant ``<base>-<ingredient>`` (its base with one ingredient dropped) is named
"<base's name> − <ingredient>" (U+2212, a minus sign), and ``<base>-seedtuned`` (its base with the
seed-tuned gains instead of the robust defaults) "<base's name> (seed-tuned)". A name that is not a
preset (a controller of one's own configuration) shows as it is, or as a variant of a known base.
"""

from ..control.presets import SEED_TUNED_SUFFIX

VARIANT_SEPARATOR = " \u2212 "
"""Between a base's name and the ingredient a variant drops: "Proposed − funnel"."""

BASE_LABELS = {
    "ppstsmc": "Proposed",
    "eerl": "EERL",
    "ifpprl": "IFPRRL",
    "sta": "STA",
    "pid": "PID",
    "se3": "SE(3)",
}
"""Display name of each base controller."""

SEED_TUNED_LABEL = " (seed-tuned)"
"""After a base's name: the base with the seed-tuned gains, "Proposed (seed-tuned)"."""

LABELS = {
    **BASE_LABELS,
    **{f"{b}{SEED_TUNED_SUFFIX}": f"{name}{SEED_TUNED_LABEL}" for b, name in BASE_LABELS.items()},
    **{
        f"ppstsmc-{i}": f"Proposed{VARIANT_SEPARATOR}{i}"
        for i in (
            "funnel",
            "surface",
            "expgain",
            "observer",
            "freestart",
            "satwiden",
            "recovery",
            "antiwindup",
            "robust",
        )
    },
    **{
        f"{b}-observer": f"{BASE_LABELS[b]}{VARIANT_SEPARATOR}observer" for b in ("eerl", "ifpprl", "sta", "pid", "se3")
    },
}
"""Controller name (the JSON key, a preset of ``control.presets.PRESETS``) -> display name."""


def label(name: str) -> str:
    """The display name of controller ``name``: ``LABELS``, else "<base's name> − <ingredient>" for a
    variant of a known base, else ``name`` itself."""
    if name in LABELS:
        return LABELS[name]
    base, sep, ingredient = name.partition("-")
    if sep and ingredient and base in BASE_LABELS:
        return f"{BASE_LABELS[base]}{VARIANT_SEPARATOR}{ingredient}"
    return name


def described(name: str) -> str:
    """``label(name)`` followed by the key in brackets when they differ: "Proposed (ppstsmc)"."""
    text = label(name)
    return text if text == name else f"{text} ({name})"
