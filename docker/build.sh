#!/usr/bin/env bash
# Build the pkm image offline: a wheelhouse on the host, then `docker build --network none`.
#
#   docker/build.sh                                      # base python:3.11-slim-bookworm
#   PKM_BASE_IMAGE=pkm-base:bookworm docker/build.sh     # the debootstrap base (no registry)
#
# Environment: PKM_IMAGE (default pkm:latest), PKM_BASE_IMAGE, PYTHON (a Python 3.11 with pip
# on Linux x86_64, like the image's; default .venv/bin/python, else python3), PKM_CACHE
# (default ~/.cache/pkm-containers: the third-party wheels, kept per requirements hash).
#
# 1. Third-party wheels: `pip wheel -r docker/requirements.txt -c requirements.txt`, which
#    downloads them (and builds the one sdist, empy) once per change of either file.
# 2. pkm_ros and pkm_interfaces_py: wheels built from the checkout as it is (config/ included).
# 3. docker build in a staged context (Dockerfile, wheels/, pkm/ with pkm_node.py): the image's pip
#    installs with --no-index, so the build needs no network unless the base lacks libgomp1.
set -euo pipefail

HERE="$(cd "$(dirname "$0")" && pwd)"
REPO="$(dirname "$HERE")"
IMAGE="${PKM_IMAGE:-pkm:latest}"
BASE="${PKM_BASE_IMAGE:-python:3.11-slim-bookworm}"
CACHE="${PKM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/pkm-containers}"
if [ -z "${PYTHON:-}" ]; then
    if [ -x "$REPO/.venv/bin/python" ]; then PYTHON="$REPO/.venv/bin/python"; else PYTHON=python3; fi
fi

"$PYTHON" - <<'EOF' || exit 1
import platform, sys
if sys.version_info[:2] != (3, 11) or platform.machine() != "x86_64" or sys.platform != "linux":
    sys.exit(f"docker/build.sh: the wheelhouse needs CPython 3.11 on Linux x86_64 (the image's), "
             f"PYTHON is {sys.version.split()[0]} on {sys.platform} {platform.machine()}")
EOF

if ! docker image inspect "$BASE" >/dev/null 2>&1 && ! docker pull -q "$BASE" >/dev/null 2>&1; then
    echo "docker/build.sh: base image $BASE is neither here nor pullable; without a registry:" \
         "docker/debootstrap-base.sh, then PKM_BASE_IMAGE=pkm-base:bookworm" >&2
    exit 1
fi

now() { date +%s; }
took() { echo "$(( $(now) - $1 )) s"; }
step() { echo "docker/build.sh: $*"; }

# -- 1. third-party wheels, cached by the hash of both requirement files ------------------------
t0=$(now)
key=$(cat "$HERE/requirements.txt" "$REPO/requirements.txt" | sha256sum | cut -c1-16)
wheels="$CACHE/wheels-$key"
if [ ! -f "$wheels/.complete" ]; then
    rm -rf "$wheels"
    mkdir -p "$wheels"
    "$PYTHON" -m pip wheel -qq --wheel-dir "$wheels" -r "$HERE/requirements.txt" \
        -c "$REPO/requirements.txt"
    touch "$wheels/.complete"
    step "third-party wheels: $(ls "$wheels" | grep -c '\.whl$') downloaded into $wheels ($(took "$t0"))"
else
    step "third-party wheels: cached in $wheels"
fi

# -- 2. staged build context --------------------------------------------------------------------
t0=$(now)
context="$CACHE/context"
rm -rf "$context"
mkdir -p "$context/pkm"
cp -al "$wheels" "$context/wheels" 2>/dev/null || cp -a "$wheels" "$context/wheels"
rm -f "$context/wheels/.complete"
cp "$HERE/requirements.txt" "$context/wheels/requirements.txt"
cp "$REPO/requirements.txt" "$context/wheels/constraints.txt"
cp "$HERE/Dockerfile" "$context/"
cp "$HERE/pkm_node.py" "$context/pkm/"
source_tree=$(mktemp -d /tmp/pkm-wheel-src.XXXXXX)
trap 'rm -rf "$source_tree"' EXIT
for part in pkm_ros pkm_interfaces_py config; do
    tar -C "$REPO" --exclude='*.egg-info' --exclude=build --exclude=__pycache__ -c "$part" \
        | tar -C "$source_tree" -x
done
"$PYTHON" -m pip wheel -qq --no-deps --wheel-dir "$context/pkm" \
    "$source_tree/pkm_interfaces_py" "$source_tree/pkm_ros"
step "pkm wheels: $(cd "$context/pkm" && ls *.whl | tr '\n' ' ')($(took "$t0"))"

# -- 3. the image -------------------------------------------------------------------------------
t0=$(now)
if ! docker buildx version >/dev/null 2>&1; then
    export DOCKER_BUILDKIT=0  # no buildx plugin: the classic builder (dockerd 20.10 has it)
fi
previous=$(docker image inspect -f '{{.Id}}' "$IMAGE" 2>/dev/null || true)
docker build --quiet --network none --build-arg "BASE=$BASE" -t "$IMAGE" "$context" >/dev/null
if [ -n "$previous" ] && [ "$previous" != "$(docker image inspect -f '{{.Id}}' "$IMAGE")" ]; then
    docker rmi "$previous" >/dev/null 2>&1 || true  # the image this one replaces, if unused
fi
step "image $IMAGE from $BASE ($(took "$t0"))"
