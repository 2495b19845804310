#!/bin/sh
# Builds the wasm module for Node and runs the simulation benchmark (issue 4 §6).
# Usage: scripts/bench_wasm.sh [runs]   (from the repository root)
set -e
cargo build --release --target wasm32-unknown-unknown --lib --manifest-path crate/Cargo.toml
wasm-bindgen --target nodejs --out-dir target/wasm-node target/wasm32-unknown-unknown/release/railopt.wasm
node scripts/bench_wasm.mjs target/wasm-node "${1:-3}"
