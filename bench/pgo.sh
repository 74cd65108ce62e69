#!/usr/bin/env bash
# The fastest build for this machine: the `native` profile (-C target-cpu=native,
# thin LTO, one codegen unit) with profile-guided optimisation. An instrumented
# build renders a training set (the scenes of the benchmarks, every integrator
# the side by side runs, both samplers it uses, each backend built); LLVM then
# lays out and inlines the code for the branches that set showed. Floating-point
# results are untouched: the images are bit-identical to the release build's.
#
#   bench/pgo.sh [--features embree]   ->  target/pgo/mcrender
#
# Needs LLVM's profile merger, the rustup component of the compiler in use:
#   rustup component add llvm-tools
set -euo pipefail
cd "$(dirname "$0")/.."

out=target/pgo
sysroot=$(rustc --print sysroot)
host=$(rustc -vV | sed -n 's/^host: //p')
profdata="$sysroot/lib/rustlib/$host/bin/llvm-profdata"
if [ ! -x "$profdata" ]; then
    echo "pgo: $profdata not found; install it with: rustup component add llvm-tools" >&2
    exit 1
fi

# Train Embree too when the build has it (`--features embree`, `-F embree`, `--features=...`).
accels=(bvh8)
previous=""
for arg in "$@"; do
    case "$previous $arg" in
        "--features "*embree* | "-F "*embree* | *" --features="*embree*) accels=(bvh8 embree) ;;
    esac
    previous=$arg
done

profiles="$PWD/$out/profiles"
rm -rf "$profiles" "$out/training"
mkdir -p "$profiles" "$out/training"

echo "pgo: 1/3 instrumented build" >&2
RUSTFLAGS="-C target-cpu=native -C profile-generate=$profiles" \
    cargo build --profile native --target-dir "$out/instrumented" "$@"

echo "pgo: 2/3 training renders" >&2
bin="$out/instrumented/native/mcrender"
data=crates/render/tests/data
train() {
    "$bin" render "$@" -o "$out/training/image.exr" >/dev/null 2>&1 ||
        { echo "pgo: training render failed: mcrender render $*" >&2; exit 1; }
}
for accel in "${accels[@]}"; do
    for sampler in sobol independent; do
        common=(--accel "$accel" --sampler "$sampler" -D res=128)
        for strategy in light-area light-solid-angle mis bsdf; do
            train "$data/cornell-box/scene.xml" --integrator direct --strategy "$strategy" --spp 16 "${common[@]}"
        done
        train "$data/cornell-box/scene.xml" -D max_depth=-1 --spp 8 "${common[@]}"
        train "$data/cornell-box/scene.xml" -D max_depth=2 --spp 16 "${common[@]}"
    done
    # Meshes, sphere and disk lights, many emitters: the rest of the code.
    train scenes/veach-mis/scene.xml --accel "$accel" --integrator direct --strategy mis --spp 4
    train scenes/many-lights/scene.xml --accel "$accel" --spp 4
    train "$data/emitters-everywhere/scene.xml" --accel "$accel" --spp 4
    train "$data/hazards/scene.xml" --accel "$accel" --spp 4
done
"$profdata" merge -o "$out/merged.profdata" "$profiles"

echo "pgo: 3/3 optimised build" >&2
RUSTFLAGS="-C target-cpu=native -C profile-use=$PWD/$out/merged.profdata" \
    cargo build --profile native --target-dir "$out/optimised" "$@"
cp "$out/optimised/native/mcrender" "$out/mcrender"
echo "pgo: $out/mcrender" >&2
