"""Where the workspace's shared data sit: beside the repository (as the scenario files' ../../shared paths assume).
Tests that need them skip when they are absent."""

from pathlib import Path

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
