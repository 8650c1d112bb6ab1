"""The built wheel carries protocols/ and robots/: an install outside the repo finds them."""

import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_wheel_installed_outside_the_repo_finds_its_protocol_and_robot(tmp_path: Path):
    pytest.importorskip("build")
    dist = tmp_path / "dist"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "build",
            "--wheel",
            "--no-isolation",
            "--outdir",
            str(dist),
            str(REPO),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = dist.glob("quadshake-*.whl")
    target = tmp_path / "venv"
    venv.create(target, with_pip=False)
    python = target / "bin" / "python"
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    # Install the wheel with our pip, and borrow the dependencies (not quadshake) from this venv.
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--quiet",
            "--target",
            site,
            str(wheel),
        ],
        check=True,
    )
    Path(site, "borrowed-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    where = subprocess.run(
        [
            str(python),
            "-c",
            "import quadshake_cli, quadshake_cli.paths as p; "
            "print(quadshake_cli.__file__); print(p.robots_dir() / 'go1.yaml')",
        ],
        cwd=elsewhere,
        capture_output=True,
        text=True,
        check=True,
        env=env,
    ).stdout.split()
    assert where[0].startswith(site)
    assert Path(where[1]).is_file() and where[1].startswith(site)
    shown = subprocess.run(
        [str(python), "-m", "quadshake_cli", "protocol", "show", "chappuis2024"],
        cwd=elsewhere,
        capture_output=True,
        text=True,
        env={**env, "COLUMNS": "100"},
    )
    assert shown.returncode == 0, shown.stderr
    assert "12 random + 3 passive" in shown.stdout
    assert site in shown.stdout.replace("\n", "") or "_data/protocols" in shown.stdout
