"""The `pose` law (math S4.3): law, mode machine, sample geometry, gains."""
from .law import PoseController  # noqa: F401
