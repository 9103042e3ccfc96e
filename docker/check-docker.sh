#!/usr/bin/env bash
# One line and exit 1 when this machine cannot run the container test: no docker CLI, no
# daemon it can reach, or no Compose (v2 plugin or v1 docker-compose). Never a silent pass.
if ! command -v docker >/dev/null 2>&1; then
    echo "containers-test: no docker here: install Docker Engine (the docker CLI and dockerd) and Compose" >&2
    exit 1
fi
if ! out=$(docker info 2>&1); then
    why=$(echo "$out" | grep -m1 -iE 'cannot connect|permission denied|error during connect' \
          || echo "$out" | head -1)
    echo "containers-test: docker cannot reach its daemon (${why:0:120}): start dockerd or get access to its socket" >&2
    exit 1
fi
if ! docker compose version >/dev/null 2>&1 && ! command -v docker-compose >/dev/null 2>&1; then
    echo "containers-test: no Compose: install the docker compose plugin (v2) or docker-compose (v1.28+)" >&2
    exit 1
fi
