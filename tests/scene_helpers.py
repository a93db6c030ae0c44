"""Small scenes for the tests: shipped scenes at a coarse edge, without recording unless asked."""
import json

import yaml

from morphsim.scene.parse import parse_scene

SPIRALS = yaml.safe_load(open("scenes/spirals.yaml"))


def small_spirals(record=False, **solver):
    """scenes/spirals.yaml (a log-spiral and a circle pattern across a traced interface) at edge 0.08,
    with ``solver`` keys replaced."""
    raw = json.loads(json.dumps(SPIRALS))
    raw["mesh"]["edge"] = 0.08
    raw["solver"].update(solver)
    raw["output"] = {"every": 200, "record": record, "vtu": False}
    return parse_scene(raw)
