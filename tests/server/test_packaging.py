"""``pip install .`` ships what the server needs: pages, migrations, trials and starting policies."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ["pyproject.toml", "README.md", "dm_core", "server", "web", "migrations"]
NEEDED = ["web/participant/index.html", "web/participant/app.js", "web/admin/index.html", "web/admin/admin.js",
          "migrations/env.py", "migrations/script.py.mako", "migrations/versions/0001_initial_schema.py",
          "server/trials/default.toml", "server/policies/towninfo-baseline.json",
          "server/policies/towninfo-social.json", "dm_core/domain/data/towninfo/venues.json"]


def built_tree(tmp: Path) -> Path:
    """The files a wheel holds: a real wheel when the ``wheel`` package is there, else setuptools' build_py
    (the step of bdist_wheel that gathers packages and package data), from a copy of the sources."""
    src = tmp / "src"
    src.mkdir()
    for name in SOURCES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy(p, src / name)
    out = tmp / "lib"
    if importlib.util.find_spec("wheel") is not None:
        r = subprocess.run([sys.executable, "-m", "pip", "wheel", ".", "-w", str(tmp / "dist"), "--no-deps",
                            "--no-build-isolation", "-q"], cwd=src, check=True, timeout=300, capture_output=True,
                           text=True)
        (whl,) = (tmp / "dist").glob("socialdm-*.whl")
        zipfile.ZipFile(whl).extractall(out)
    else:
        r = subprocess.run([sys.executable, "-c", "import setuptools; setuptools.setup()", "-q", "build_py",
                            "--build-lib", str(out)], cwd=src, check=True, timeout=300, capture_output=True,
                           text=True)
    (tmp / "build.log").write_text(r.stdout + r.stderr)
    return out


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    return built_tree(tmp_path_factory.mktemp("pkg"))


def test_the_package_holds_pages_migrations_trials_and_policies(tree):
    missing = [p for p in NEEDED if not (tree / p).is_file()]
    assert missing == []
    assert not (tree / "tests").exists()


def test_the_installed_tree_migrates_and_loads_the_default_trial(tree, tmp_path):
    script = """
import sys
from server import migrate
from server.app import _web_dir
from server.trial import load_trial
migrate.upgrade(sys.argv[1])
config, base = load_trial()
paths = [c.start_policy_path(base) for c in config.conditions]
assert all(p is not None and p.is_file() for p in paths), paths
assert (_web_dir() / "participant" / "index.html").is_file()
print(str(paths[0]), str(_web_dir()))
"""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    r = subprocess.run([sys.executable, "-c", script, f"sqlite:///{tmp_path / 'db.sqlite3'}"], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    policy, web = r.stdout.split()
    assert policy.startswith(str(tree)) and web.startswith(str(tree))


def test_building_the_package_warns_of_nothing(tree):
    log = (tree.parent / "build.log").read_text()
    assert "Warning" not in log and "deprecat" not in log.lower(), log


def test_the_server_and_its_test_client_import_without_warnings():
    """Starlette's test client warns (a UserWarning) when it runs on httpx instead of httpx2."""
    r = subprocess.run([sys.executable, "-W", "error", "-c",
                        "import fastapi.testclient, server.app, server.main, dm_core.dialogue"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_a_plain_install_brings_the_servers_libraries():
    """`pip install socialdm` is the web service: the server's libraries are core requirements, not an extra."""
    import tomllib

    core = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    names = {d.split("[")[0].split(">")[0].split("=")[0].strip().lower() for d in core}
    assert {"fastapi", "uvicorn", "sqlalchemy", "alembic", "pydantic", "pydantic-settings", "pyarrow",
            "psycopg", "fastapi-offline"} <= names
