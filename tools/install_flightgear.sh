#!/usr/bin/env bash
# Install FlightGear (Debian/Ubuntu packages, ~1.3 GB with its data) and what tpvrt's real-FlightGear
# test needs to run it headless: Xvfb (virtual X server), dbus (fgfs aborts without a session bus),
# x11-utils, and imagemagick (`import`, for the screenshot). Run as root or with sudo.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends flightgear xvfb dbus x11-utils imagemagick
FGFS="$(command -v fgfs || echo /usr/games/fgfs)"
"$FGFS" --version 2>/dev/null | head -n 1 || true
echo "fgfs: $FGFS"
echo "FlightGear data: /usr/share/games/flightgear (aircraft: $(ls /usr/share/games/flightgear/Aircraft | tr '\n' ' '))"
