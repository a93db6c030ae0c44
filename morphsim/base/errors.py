"""Every error a user can cause, one hierarchy: :class:`MorphsimError` (a ``ValueError``) and its kinds.

A message names the key path the user wrote, the value and what is allowed (``path = value: allowed``);
the command line turns any of them into exit status 2 in one place (:mod:`morphsim.cli`), without a
traceback.  Imports nothing.
"""
from __future__ import annotations

__all__ = ["MorphsimError", "SceneError", "DataError", "DesignError", "CreaseDesignError", "ProfileError",
           "StartError", "SweepError"]


class MorphsimError(ValueError):
    """A user error: bad input, or a target the method cannot reach; the message says which key and why."""


class SceneError(MorphsimError):
    """A user error in a scene file: the message names the key path, the value and what is allowed."""


class DataError(SceneError):
    """A data file that cannot be used: the message names the scene key, the value and what is allowed."""


class DesignError(MorphsimError):
    """A bad or unreachable design target: the message names the key, the value and what is allowed."""


class CreaseDesignError(DesignError):
    """A crease target the twinned spiral pairs cannot reach (the message says the reachable range)."""


class ProfileError(DesignError):
    """A target profile that no surface of revolution / no pattern of the given material realises."""


class StartError(MorphsimError):
    """A start file that cannot be used (missing, not a morphsim result, another sheet)."""


class SweepError(MorphsimError):
    """A user error in a sweep file: the message names the key path, the value and what is allowed."""
