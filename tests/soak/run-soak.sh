#!/usr/bin/env bash
# Soak and fault run against palletdockd on loopback (see soak_main.cc):
#   tests/soak/run-soak.sh [BUILD_DIR] [palletdock_soak flags...]
# Defaults: 1000 client models, 200 Dock streams x 3 images of the largest
# allowed size, 20 s of the most expensive allowed request; every phase is
# bounded. Prints RSS and latency figures; exit 0 when RSS stayed under
# --rss-limit-mb (1024, the Kubernetes limit) and SIGTERM exited cleanly.
set -euo pipefail
build=${1:-build}
[ $# -gt 0 ] && shift
cmake --build "$build" --target palletdock_soak >/dev/null
exec "$build/tests/soak/palletdock_soak" "$@"
