"""dm_core stays usable without the server's libraries: every module imports with them blocked."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SERVER_ONLY = ["fastapi", "fastapi_offline", "starlette", "uvicorn", "sqlalchemy", "alembic", "pydantic",
               "pydantic_settings", "prometheus_client", "pyarrow", "psycopg", "yaml", "orjson", "server"]

SCRIPT = """
import importlib, importlib.abc, pkgutil, sys
BLOCKED = set(sys.argv[1].split(","))

class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ImportError(f"blocked: {name}")
        return None

sys.meta_path.insert(0, Block())
import dm_core
names = [m.name for m in pkgutil.walk_packages(dm_core.__path__, "dm_core.") if not m.name.endswith("__main__")]
for name in names:
    importlib.import_module(name)
leaked = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
assert not leaked, leaked
print(len(names))
"""


def test_every_dm_core_module_imports_without_the_server_libraries():
    r = subprocess.run([sys.executable, "-c", SCRIPT, ",".join(SERVER_ONLY)], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert int(r.stdout.strip()) > 40


def test_the_block_itself_refuses_a_server_library():
    r = subprocess.run([sys.executable, "-c", SCRIPT.replace("import dm_core", "import fastapi"),
                        ",".join(SERVER_ONLY)], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "blocked: fastapi" in r.stderr
