"""The Go1 wire format's test vectors (docs/specs/go1-lowcmd-vectors.json), read once."""

from __future__ import annotations

import json
from pathlib import Path

VECTORS_PATH = Path(__file__).parents[2] / "docs" / "specs" / "go1-lowcmd-vectors.json"
VECTORS = json.loads(VECTORS_PATH.read_text())
