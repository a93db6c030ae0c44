"""Pictures a person would rather look at than read: the reference patterns and interface nets
(``reference``), crease curvature profiles and the fig. 9 crease (``crease``).  Matplotlib only on use.

May import: ``morphsim.pipeline`` and below (in practice the theory's interface nets and plain arrays).
"""
