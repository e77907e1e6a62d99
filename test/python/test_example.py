"""examples/histograms.py runs on 30 frames and writes its PNG."""
import os
import subprocess
import sys

from conftest import FRAMES, ROOT


def test_histograms_example(recording, tmp_path):
    png = tmp_path / "dong.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "histograms.py"), str(recording),
                        "--frames", str(FRAMES), "--threads", "2", "--out", str(png)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert f"in {FRAMES} frames" in r.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
