"""Run the shipped scenes and compare them with what the paper (and morphsim's exact references) predict:
``docs/validation.md`` / ``.json`` and the fig. 9 PNGs.

    python tools/validate_scenes.py                      # every scene in scenes/, shipped resolution
    python tools/validate_scenes.py twin_cones circle_elliptic --edge 0.05   # a quick, coarse look
    python tools/validate_scenes.py --reuse              # analyse out/<name>/final.vtu where present

A thin command line over ``morphsim.validation.check_scenes`` (the same as ``morphsim check-scenes``, with the
report in ``docs/`` and the runs in ``out/<name>/`` of this checkout); the checks themselves are
``morphsim.validation.references``.  A coarse look (``--edge``) reports into ``out/coarse-EDGE/``.
"""
from __future__ import annotations

import argparse
import os
import sys

from morphsim.validation import check_scenes

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    check_scenes.add_arguments(ap)
    args = ap.parse_args(argv)
    if args.report_dir is None and args.edge is None:
        args.report_dir = os.path.join(ROOT, "docs")
    args.scenes_dir = args.scenes_dir or os.path.join(ROOT, "scenes")
    return check_scenes.run(args, out_root=os.path.join(ROOT, "out"), command="python tools/validate_scenes.py")


if __name__ == "__main__":
    sys.exit(main())
