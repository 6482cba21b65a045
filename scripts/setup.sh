#!/usr/bin/env bash
# Installs what gpm needs, builds it, validates every example scene and renders the demo catalog
# through the job server on its embedded SQLite store (out/demo/ gets the images and stats).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=ON
cmake --build build-release -j2
GPM=build-release/cli/gpm

echo "== validating scenes/"
"$GPM" validate scenes/*.yaml scenes/catalogs/*.yaml

echo "== rendering the demo catalog on the embedded job store"
DATA=out/demo-store
mkdir -p "$DATA" out/demo
PORT=${GPM_PORT:-18080}
"$GPM" serve --data "$DATA" --host 127.0.0.1 --port "$PORT" > out/demo-server.log 2>&1 &
SERVER=$!
trap 'kill $SERVER 2>/dev/null || true; wait $SERVER 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do
  curl -fsS "http://127.0.0.1:$PORT/healthz" >/dev/null 2>&1 && break
  sleep 0.1
done
"$GPM" submit scenes/catalogs/demo.yaml --server "http://127.0.0.1:$PORT" --wait -o out/demo
echo "== done: out/demo/ (images, contact sheet, stats table); server log: out/demo-server.log"
