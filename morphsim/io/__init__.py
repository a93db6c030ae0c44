"""Files in and out: programmed data from mesh and grid files (``data``), run outputs (``output``: final.vtu,
summary.json and the strain bar), Rerun recordings (``record``), starting shapes from earlier results
(``restart``).

May import: ``morphsim.theory``, ``morphsim.geometry``, ``morphsim.base``.  Nothing here solves.
"""
