"""No Docker engine runs here, so check what can be checked of docker/: every path the images and
compose files name exists in the repository, every command they run is a real `weldsph` command
line, every WELDSPH_* variable is one the configuration reads, and the build matches the Makefile."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
import yaml

from weldsph.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
DOCKER = ROOT / "docker"
CONFIG_SOURCE = (ROOT / "server" / "weldsph" / "config.py").read_text()


def _dockerfile_instructions():
    text = (DOCKER / "Dockerfile").read_text().replace("\\\n", " ")
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            word, _, rest = line.partition(" ")
            yield word.upper(), rest.strip()


def _compose_files():
    return sorted(DOCKER.glob("compose*.yml"))


def _check_cli(argv: list[str]) -> None:
    assert argv[0] == "weldsph", argv
    build_parser().parse_args(argv[1:])   # SystemExit on an unknown command or flag


def test_dockerfile_copies_only_existing_paths():
    copies = [rest for word, rest in _dockerfile_instructions() if word == "COPY"]
    assert copies
    for rest in copies:
        if rest.startswith("--from="):
            continue
        *sources, _dest = shlex.split(rest)
        for src in sources:
            assert (ROOT / src).exists(), f"Dockerfile copies {src}, which is not in the repo"


def test_dockerfile_runs_a_real_command_and_builds_like_the_makefile():
    instructions = list(_dockerfile_instructions())
    cmd = [rest for word, rest in instructions if word == "CMD"]
    assert len(cmd) == 1
    _check_cli(yaml.safe_load(cmd[0]))
    runs = " ".join(rest for word, rest in instructions if word == "RUN")
    # Same build as `make build-cuda`: scikit-build-core over server/ with the CUDA backend required.
    assert "WELDSPH_CUDA=ON" in runs and "./server" in runs
    makefile = (ROOT / "Makefile").read_text()
    assert "WELDSPH_CUDA=$(1)" in makefile and "-e server" in makefile
    # The CUDA image is the toolkit release the Makefile pins for compile checks.
    pin = re.search(r"nvidia-cuda-nvcc==(\d+\.\d+)", makefile).group(1)
    arg = re.search(r"ARG CUDA_VERSION=(\d+\.\d+)", (DOCKER / "Dockerfile").read_text()).group(1)
    assert pin == arg, f"Dockerfile CUDA {arg} != Makefile CUDA {pin}"
    assert "server/requirements-dev.txt" in (DOCKER / "Dockerfile").read_text()


@pytest.mark.parametrize("path", _compose_files(), ids=lambda p: p.name)
def test_compose_services(path):
    doc = yaml.safe_load(path.read_text())
    assert doc["services"], path
    for name, svc in doc["services"].items():
        build = svc.get("build")
        if build:
            context = (path.parent / build["context"]).resolve()
            assert context == ROOT, f"{path.name}:{name} builds from {context}"
            assert (context / build["dockerfile"]).is_file()
        _check_cli(svc["command"])
        for var in svc.get("environment", {}) or {}:
            if var.startswith("WELDSPH_"):
                assert f'"{var}"' in CONFIG_SOURCE, f"{path.name}:{name}: {var} is not read by config.py"


def test_dockerfile_env_is_read_by_config():
    for word, rest in _dockerfile_instructions():
        if word == "ENV":
            for var in re.findall(r"(WELDSPH_\w+)=", rest):
                assert f'"{var}"' in CONFIG_SOURCE, f"Dockerfile sets {var}, config.py never reads it"
