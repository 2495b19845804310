#!/usr/bin/env sh
# Builds the crate as wasm (release), generates Node bindings with wasm-bindgen 0.2.130 into
# target/wasm-bench-nodejs (not committed) and runs the contact benchmark under Node.
# usage: scripts/bench-contact-wasm.sh [EVALUATIONS] [RUNS]
set -eu
cd "$(dirname "$0")/.."
cargo build --release --lib --target wasm32-unknown-unknown
wasm-bindgen --target nodejs --out-dir target/wasm-bench-nodejs target/wasm32-unknown-unknown/release/railopt.wasm
node scripts/bench-contact-wasm.mjs target/wasm-bench-nodejs "${1:-20000}" "${2:-7}"
