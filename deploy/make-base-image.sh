#!/usr/bin/env bash
# make-base-image.sh - a Debian 12 (bookworm) base image tarball made locally with debootstrap,
# for building the Dockerfile where no registry is reachable:
#
#   deploy/make-base-image.sh OUT.tar            (then: podman import OUT.tar NAME)
#
# The mirror is the first Debian mirror in this machine's own apt sources (deb822 .sources files or
# sources.list), or $DEBIAN_MIRROR when set. Needs root and debootstrap (scripts/install-deps.sh deploy).
set -euo pipefail

out=${1:?usage: make-base-image.sh OUT.tar}

mirror=${DEBIAN_MIRROR:-}
if [ -z "$mirror" ]; then
    # deb822: "URIs: http://deb.debian.org/debian" in a stanza whose Suites name bookworm.
    for f in /etc/apt/sources.list.d/*.sources; do
        [ -r "$f" ] || continue
        mirror=$(awk '
            /^[[:space:]]*$/ { if (uri != "" && suites ~ /(^| )bookworm( |$)/) { print uri; exit } uri=""; suites=""; next }
            /^URIs:/ { uri=$2 }
            /^Suites:/ { $1=""; suites=$0 " " }
            END { if (uri != "" && suites ~ /(^| )bookworm( |$)/) print uri }' "$f" | head -n 1)
        [ -n "$mirror" ] && break
    done
fi
if [ -z "$mirror" ] && [ -r /etc/apt/sources.list ]; then
    mirror=$(awk '$1 == "deb" && $3 == "bookworm" { print $2; exit }' /etc/apt/sources.list)
fi
if [ -z "$mirror" ]; then
    echo "make-base-image.sh: no Debian bookworm mirror in the apt sources; set DEBIAN_MIRROR" >&2
    exit 2
fi

root=$(mktemp -d "${TMPDIR:-/tmp}/ppj-base.XXXXXX")
trap 'rm -rf "$root"' EXIT

echo "make-base-image.sh: debootstrap bookworm from $mirror" >&2
debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1 || {
    tail -n 30 "$root.log" >&2; rm -f "$root.log"; exit 1; }
rm -f "$root.log"
# Keep the image small: no package lists or caches (the Dockerfile runs apt-get update itself).
rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/archives/*.deb
tar -C "$root" -c . >"$out.tmp"
mv "$out.tmp" "$out"
echo "make-base-image.sh: wrote $out ($(du -h "$out" | cut -f1))" >&2
