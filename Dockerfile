# socialdm trial server: `docker build -t socialdm .` then
# `docker run -p 8000:8000 -v socialdm-data:/data -e SOCIALDM_ADMIN_TOKEN=<secret> socialdm`
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    SOCIALDM_DATABASE_URL=sqlite:////data/socialdm.sqlite3

RUN groupadd --system socialdm && useradd --system --gid socialdm --home-dir /app --shell /usr/sbin/nologin socialdm

WORKDIR /app
# The pinned versions of the lock (`make lock` regenerates it), then the project itself without resolving again.
COPY requirements/server.txt ./requirements/server.txt
RUN pip install -r requirements/server.txt
COPY pyproject.toml README.md ./
COPY dm_core ./dm_core
COPY server ./server
COPY migrations ./migrations
COPY web ./web
RUN pip install --no-deps . && mkdir -p /data && chown socialdm:socialdm /data

USER socialdm
VOLUME ["/data"]
EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
  CMD python -c "import urllib.request, sys; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status == 200 else 1)"

# `serve` runs `alembic upgrade head` on the database before it starts.
CMD ["socialdm", "serve", "--host", "0.0.0.0", "--port", "8000"]
