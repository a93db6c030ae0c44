"""The discrete sheet: the model (mass-spring-plus-hinge shell arrays, ``model``), the programmed metric on
a mesh (``programmed``), the energy terms one per module (``terms``), the model's scales and stable step
(``scales``), strain and curvature measures on a discrete sheet (``measures``), the NumPy reference of the
backends' interface (``reference``) and the backend registry (``backends``, adapting a Model to
``kernels``).

May import: ``morphsim.scene`` (specs only), ``morphsim.io``, ``morphsim.theory``, ``morphsim.geometry``,
``morphsim.base``, ``kernels``.
"""
