"""Write the shipped JSON Schemas, ``morphsim/io/schemas/{scene,sweep,design}.schema.json``, from their
generators (``morphsim schema KIND``, :data:`morphsim.cli.SCHEMAS`)::

    python tools/make_schemas.py            # write them
    python tools/make_schemas.py --check    # exit 1 (naming the files) where a shipped file is stale

``tests/test_schema.py`` checks that the shipped files equal the generators' output; run this after adding a
key to a schema.
"""
from __future__ import annotations

import argparse
import os
import sys

from morphsim.cli import SCHEMAS, schema_text

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FOLDER = os.path.join(ROOT, "morphsim", "io", "schemas")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 where a file is stale")
    args = ap.parse_args(argv)
    os.makedirs(FOLDER, exist_ok=True)
    stale = []
    for kind in SCHEMAS:
        path = os.path.join(FOLDER, f"{kind}.schema.json")
        text = schema_text(kind)
        old = open(path, encoding="utf-8").read() if os.path.exists(path) else None
        if old == text:
            continue
        stale.append(os.path.relpath(path, ROOT))
        if not args.check:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
    verb = "stale" if args.check else "written"
    print(f"{verb}: {', '.join(stale)}" if stale else "the shipped schemas are up to date")
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
