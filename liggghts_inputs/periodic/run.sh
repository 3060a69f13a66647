#!/usr/bin/env bash
# Regenerates fixtures/liggghts_periodic with the Debian LIGGGHTS (see fixtures/README.md):
#   apt-get install -y --no-install-recommends liggghts
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
DEST="$HERE/../../fixtures/liggghts_periodic"
WORK="$(mktemp -d /tmp/rca_periodic.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/post"
cp "$HERE/in.periodic" "$WORK/"
(cd "$WORK" && liggghts -in in.periodic -log log.periodic > screen.txt)
rm -rf "$DEST"
mkdir -p "$DEST"
mv "$WORK"/post/* "$WORK/log.periodic" "$DEST/"
cp "$HERE/scene.toml" "$DEST/"
ls "$DEST"
