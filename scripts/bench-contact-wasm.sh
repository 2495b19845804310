#!/usr/bin/env sh
# Builds the crate as wasm (release), generates Node bindings with wasm-bindgen 0.2.130 into
# target/wasm-bench-nodejs (not committed), optimises them with wasm-opt -O3 as `npm run build`
# does (RAW=1: not) and runs the contact benchmark under Node.
# usage: scripts/bench-contact-wasm.sh [EVALUATIONS] [RUNS]
set -eu
cd "$(dirname "$0")/.."
cargo build --release --lib --target wasm32-unknown-unknown
wasm-bindgen --target nodejs --out-dir target/wasm-bench-nodejs target/wasm32-unknown-unknown/release/railopt.wasm
# the root package.json says "type": "module"; the nodejs bindings are CommonJS
echo '{"type":"commonjs"}' > target/wasm-bench-nodejs/package.json
if [ "${RAW:-0}" != 1 ]; then
  node_modules/.bin/wasm-opt -O3 --enable-bulk-memory --enable-multivalue --enable-mutable-globals \
    --enable-nontrapping-float-to-int --enable-reference-types --enable-sign-ext \
    target/wasm-bench-nodejs/railopt_bg.wasm -o target/wasm-bench-nodejs/railopt_bg.wasm
fi
node scripts/bench-contact-wasm.mjs target/wasm-bench-nodejs "${1:-20000}" "${2:-7}"
