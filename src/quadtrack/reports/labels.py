"""Display names of the controllers: one for every preset (``control.presets.PRESETS``), shared by the
figures, the report and the tables, so a controller is called the same everywhere.

A base controller is called by its record's ``label`` (control/controllers.py: the paper's methods keep
the paper's names, the proposed controller, EERL, IFPRRL; the other bases their usual abbreviations); a
variant ``<base>-<ingredient>`` (its base with one ingredient dropped) is named "<base's name> −
<ingredient>" (U+2212, a minus sign), and ``<base>-<set>`` (its base with another gain set than the
robust defaults) "<base's name> (<set's label>)", e.g. "Proposed (paper-tuned)". A name that is not a
preset (a controller of one's own configuration) shows as it is, or as a variant of a known base.
"""

from ..control.controllers import CONTROLLERS, GAIN_SETS, ROBUST, split_name
from ..control.presets import PRESETS

VARIANT_SEPARATOR = " \u2212 "
"""Between a base's name and the ingredient a variant drops: "Proposed − funnel"."""


def label(name: str) -> str:
    """The display name of controller ``name``: its base's label (``controllers.CONTROLLERS``), followed
    by " (<gain set's label>)" or " − <ingredient>" for a variant, else ``name`` itself."""
    base, variant = split_name(name)
    if base not in CONTROLLERS or (name != base and not variant):
        return name
    text = CONTROLLERS[base].label
    if name == base:
        return text
    if variant in GAIN_SETS and variant != ROBUST:
        return f"{text} ({GAIN_SETS[variant].label})"
    return f"{text}{VARIANT_SEPARATOR}{variant}"


LABELS = {name: label(name) for name in PRESETS}
"""Controller name (the JSON key, a preset of ``control.presets.PRESETS``) -> display name."""


def described(name: str) -> str:
    """``label(name)`` followed by the key in brackets when they differ: "Proposed (ppstsmc)"."""
    text = label(name)
    return text if text == name else f"{text} ({name})"
