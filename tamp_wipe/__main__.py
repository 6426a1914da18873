"""``python -m tamp_wipe``: the ``tamp-wipe`` command line (:func:`tamp_wipe.cli.main`)."""

import sys

from tamp_wipe.cli import main

if __name__ == "__main__":
    sys.exit(main())
