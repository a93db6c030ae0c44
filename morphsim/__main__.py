"""``python -m morphsim ...`` is the ``morphsim`` command."""
import sys

from .cli import main

sys.exit(main())
