"""``python -m morphsim ...`` is the ``morphsim`` command."""
import sys

from morphsim.cli import main

sys.exit(main())
