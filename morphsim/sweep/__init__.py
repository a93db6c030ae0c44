"""Families of runs: the sweep file (``spec``), one run in its own process (``task``), how it is started
(``launch``: forked template or fresh interpreter), the engine with its pools and progress (``engine``),
the results table (``table``), the collected figures (``figures``) and the report (``report``).

May import: ``morphsim.design`` and below; Dask only inside the engine, on use.
"""
from morphsim.base.lazy import lazy_exports

_EXPORTS = {
    "SweepError": "morphsim.base.errors",
    "run_sweep": "engine", "execute": "engine", "is_complete": "engine", "SweepResult": "engine", "add_arguments": "engine", "main": "engine", "STATUS": "engine",
    "write_table": "table", "read_table": "table", "ROW_TAIL": "table",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
