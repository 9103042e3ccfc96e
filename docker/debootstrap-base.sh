#!/usr/bin/env bash
# A base image for docker/Dockerfile where no image registry is reachable (CI here): Debian
# bookworm (Python 3.11, venv, libgomp1) from Debian's packages with debootstrap, imported as
# a local image. Needs root, debootstrap and a running docker daemon. The root file system is
# cached as a tarball, so a second machine run only imports it.
#
#   docker/debootstrap-base.sh [TAG]        # default pkm-base:bookworm
#   make containers-test PKM_BASE_IMAGE=pkm-base:bookworm
set -euo pipefail

TAG="${1:-pkm-base:bookworm}"
CACHE="${PKM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/pkm-containers}"
PACKAGES=python3,python3-venv,python3-pip,ca-certificates,libgomp1
RECIPE=$( (echo "$PACKAGES"; sed -n '/^if \[ ! -s/,$p' "$0") | sha256sum | cut -c1-12)
TARBALL="$CACHE/debootstrap-bookworm-$RECIPE.tar"

if [ "$(docker image inspect -f '{{index .Config.Labels "pkm.recipe"}}' "$TAG" 2>/dev/null)" \
        = "$RECIPE" ]; then
    echo "base image $TAG: already present"
    exit 0
fi

mirror() {  # the Debian mirror apt uses here (deb822 or one-line format), else deb.debian.org
    local uri
    uri=$(grep -hsE '^(URIs:|deb )' /etc/apt/sources.list.d/*.sources /etc/apt/sources.list \
          /etc/apt/sources.list.d/*.list 2>/dev/null | grep -v security \
          | sed -E 's/^URIs:[[:space:]]*//; s/^deb[[:space:]]+(\[[^]]*\][[:space:]]+)?//' \
          | awk '{print $1; exit}')
    echo "${DEBIAN_MIRROR:-${uri:-http://deb.debian.org/debian}}"
}

if [ ! -s "$TARBALL" ]; then
    command -v debootstrap >/dev/null || {
        echo "debootstrap-base: debootstrap is not installed (apt-get install debootstrap)" >&2
        exit 1
    }
    mkdir -p "$CACHE"
    rootfs=$(mktemp -d /tmp/pkm-rootfs.XXXXXX)
    trap 'rm -rf "$rootfs"' EXIT
    debootstrap --variant=minbase --include="$PACKAGES" bookworm "$rootfs" "$(mirror)" \
        >"$CACHE/debootstrap.log" 2>&1 || {
        echo "debootstrap-base: debootstrap failed, see $CACHE/debootstrap.log" >&2
        exit 1
    }
    rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
    chmod 755 "$rootfs"  # mktemp made it 0700: the image's / must be searchable by every user
    tar -C "$rootfs" -c . >"$TARBALL.part"
    mv "$TARBALL.part" "$TARBALL"
fi
docker import --change 'CMD ["/bin/bash"]' --change "LABEL pkm.recipe=$RECIPE" \
    "$TARBALL" "$TAG" >/dev/null
echo "base image $TAG: imported from $TARBALL"
