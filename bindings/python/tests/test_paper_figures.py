"""examples/python/paper_figures.py --quick writes its four PNG files, each a real picture:
a valid PNG of a plausible size with a drawing on it (not a blank canvas)."""
import os
import struct
import subprocess
import sys

import pytest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                      "examples", "python", "paper_figures.py")
NAMES = ["fig03_bifurcation.png", "fig04_phase_50.60.png", "fig05_phase_58.60.png",
         "fig06_phase_66.98.png"]


def test_quick_figures(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib.image
    import numpy as np
    out = tmp_path / "figs"
    p = subprocess.run([sys.executable, SCRIPT, str(out), "--quick"], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert sorted(os.listdir(out)) == NAMES
    for name in NAMES:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        width, height = struct.unpack(">II", data[16:24])
        assert 300 <= width <= 4000 and 300 <= height <= 4000, (name, width, height)
        img = matplotlib.image.imread(str(out / name))[:, :, :3]
        ink = np.any(img < 0.9, axis=2).mean()  # share of pixels that are not (near) white
        assert 0.01 < ink < 0.6, (name, ink)
        assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20, name
