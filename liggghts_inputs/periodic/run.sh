#!/usr/bin/env bash
# Regenerates fixtures/liggghts_periodic (in.periodic), with `run.sh triclinic`
# fixtures/liggghts_triclinic (in.triclinic), both with the Debian LIGGGHTS, or with `run.sh
# lammps` fixtures/lammps_triclinic (in.triclinic_lammps) with the Debian LAMMPS (see
# fixtures/README.md):
#   apt-get install -y --no-install-recommends liggghts lammps
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
CASE="${1:-periodic}"
case "$CASE" in
periodic | triclinic) ENGINE=liggghts DECK="in.$CASE" NAME="liggghts_$CASE" ;;
lammps) ENGINE=lmp DECK=in.triclinic_lammps NAME=lammps_triclinic ;;
*) echo "usage: run.sh [periodic|triclinic|lammps]" >&2 && exit 2 ;;
esac
DEST="$HERE/../../fixtures/$NAME"
WORK="$(mktemp -d /tmp/rca_periodic.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/post"
cp "$HERE/$DECK" "$WORK/"
(cd "$WORK" && "$ENGINE" -in "$DECK" -log "log.$CASE" > screen.txt)
rm -rf "$DEST"
mkdir -p "$DEST"
mv "$WORK"/post/* "$WORK/log.$CASE" "$DEST/"
if [ "$CASE" = lammps ]; then
    sed 's/atoms_\*\.liggghts/atoms_*.lammps/; /^pair_/d' "$HERE/scene.toml" > "$DEST/scene.toml"
else
    cp "$HERE/scene.toml" "$DEST/"
fi
ls "$DEST"
