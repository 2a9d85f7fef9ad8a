#!/usr/bin/env bash
# Fetches the Debian source packages a board build compiles from (mbedtls, lwip), without
# touching the system's apt configuration, and unpacks them under build/_sources/ (never
# committed). Idempotent: nothing is fetched when the unpacked tree is there.
# Usage: fetch-sources.sh [repo-root]     (no root needed)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
dest=$root/build/_sources
mkdir -p "$dest"
want=(mbedtls lwip)
missing=()
for p in "${want[@]}"; do
  [ -f "$dest/$p.stamp" ] || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "fetch-sources: ${want[*]} present in $dest"
  exit 0
fi
apt_dir=$dest/apt
mkdir -p "$apt_dir/lists/partial" "$apt_dir/parts"
mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
mirror=${mirror:-http://deb.debian.org/debian}
cat > "$apt_dir/parts/lieact-src.sources" <<SRC
Types: deb-src
URIs: $mirror
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$apt_dir/parts"
      -o "Dir::State::Lists=$apt_dir/lists" -o Debug::NoLocking=1)
mkdir -p "$root/build/logs"
log=$root/build/logs/fetch-sources.log
echo "fetch-sources: fetching ${missing[*]} (apt-get's output in $log)"
fail() {
  tail -n 30 "$log" >&2
  echo "fetch-sources: apt-get failed (whole output: $log)" >&2
  exit 1
}
apt-get "${opts[@]}" update -qq >"$log" 2>&1 || fail
for p in "${missing[@]}"; do
  (cd "$dest" && apt-get "${opts[@]}" source --download-only "$p") >>"$log" 2>&1 || fail
  orig=$(ls "$dest"/"${p}"_*.orig.tar.* | head -n1)
  rm -rf "$dest/$p"
  mkdir -p "$dest/$p"
  tar -xf "$orig" -C "$dest/$p" --strip-components=1
  echo "$(basename "$orig")" > "$dest/$p.stamp"
  echo "fetch-sources: $p from $(basename "$orig") in $dest/$p"
done
