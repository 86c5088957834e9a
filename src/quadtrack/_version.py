"""The package's version, apart so that modules inside the package need not import its ``__init__``."""

__version__ = "0.2.0"
