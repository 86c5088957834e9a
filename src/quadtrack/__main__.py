import os
import sys

from .cli import INTERRUPTED, main

status = main()
if status == INTERRUPTED:
    # A KeyboardInterrupt that ends code run from a string (exec of a str, as some imports do) sets
    # CPython's "unhandled KeyboardInterrupt" flag although main catches it, and under ``python -m`` the
    # interpreter then ends itself by SIGINT after main's message: end here, output flushed (the console
    # script, run as a file, does not have this check).
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
sys.exit(status)
