#!/usr/bin/env bash
# Installs every Debian package palletdock's build and tests need. Idempotent:
# quiet and quick when everything is already there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libceres-dev libopencv-dev
  libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc
  openssl  # tests/server/tls_integration_test makes its certificates with it
  prometheus-cpp-dev libmicrohttpd-dev prometheus
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-yaml yamllint
  python3-grpcio python3-protobuf  # the Python client (client/python) and its test
  chromium chromium-driver  # the fleet page's browser test (tests/client/fleet_page_browser_test.py)
  haproxy  # deploy/haproxy and tests/server/replica_failover_integration_test (three replicas behind it)
  clang-14 libclang-rt-14-dev
  libpaho-mqttpp-dev libpaho-mqtt-dev mosquitto  # the VDA 5050 agent (client/vda5050) and its broker test
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done" >&2
