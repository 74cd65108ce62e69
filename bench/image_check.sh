#!/usr/bin/env bash
# The check renders: small renders of every integrator, strategy, sampler and
# shipped scene, each written as EXR, with a SHA-256 manifest. A refactor that
# claims "same images" runs this before and after and compares the manifests:
#
#   bench/image_check.sh target/check-before            # on the old commit
#   bench/image_check.sh target/check-after             # on the new one
#   diff target/check-before/SHA256SUMS target/check-after/SHA256SUMS
#
# Usage: bench/image_check.sh OUT_DIR [BINARY]   (BINARY: target/release/mcrender)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: bench/image_check.sh OUT_DIR [BINARY]}
bin=${2:-target/release/mcrender}
if [ "$bin" = target/release/mcrender ]; then cargo build --release -q; fi
mkdir -p "$out"
rm -f "$out"/*.exr "$out/SHA256SUMS"

data=crates/render/tests/data
cases=()
add() { cases+=("$*"); }
# The Cornell box (built in): every direct strategy, MIS variants, path tracing.
for s in uniform-hemisphere theta-phi cosine bsdf light-area light-solid-angle mis; do
    add "cornell-$s|-D res=48 --spp 8 --strategy $s"
done
add "cornell-mis-balance|-D res=48 --spp 8 --strategy mis --mis-heuristic balance"
add "cornell-mis-beta3|-D res=48 --spp 8 --strategy mis --mis-heuristic power --mis-beta 3"
add "cornell-mis-n3x2|-D res=48 --spp 4 --strategy mis --light-samples 3 --bsdf-samples 2"
add "cornell-path|-D res=48 --spp 8 --integrator path --max-depth -1"
add "cornell-path-d2|-D res=48 --spp 8 --integrator path --max-depth 2"
add "cornell-path-d5|-D res=48 --spp 8 --integrator path --max-depth 5"
add "cornell-path-nee-off|-D res=48 --spp 8 --integrator path --nee off"
add "cornell-path-uniform|-D res=48 --spp 8 --integrator path --bounce uniform"
add "cornell-path-cosine|-D res=48 --spp 8 --integrator path --bounce cosine"
for n in area solid-angle auto; do
    add "cornell-path-nee-$n|-D res=48 --spp 8 --integrator path --nee-sampling $n"
done
add "cornell-albedo|-D res=48 --spp 2 --integrator albedo"
add "cornell-normals|-D res=48 --spp 2 --integrator normals"
# Shipped and test scenes: glossy Phong, points, spheres, disks, many lights, meshes.
add "hazards-path|$data/hazards/scene.xml --spp 4"
add "hazards-mis|$data/hazards/scene.xml --spp 4 --strategy mis --light-allocation per-light"
add "hazards-bsdf|$data/hazards/scene.xml --spp 4 --strategy bsdf"
add "sphere-light|scenes/sphere-light/scene.xml --spp 4 -D max_depth=-1"
add "sphere-light-cone|scenes/sphere-light/scene.xml --spp 8 --strategy light-solid-angle"
add "emitters-everywhere|$data/emitters-everywhere/scene.xml --spp 4"
add "many-lights-power|scenes/many-lights/scene.xml -D res=48 --spp 4 --strategy light-solid-angle --light-pick power"
add "many-lights-area|scenes/many-lights/scene.xml -D res=48 --spp 4 --strategy light-area --light-pick area"
add "many-lights-per-light|scenes/many-lights/scene.xml -D res=32 --spp 1 --strategy mis --light-allocation per-light"
add "many-lights-path|scenes/many-lights/scene.xml -D res=48 --spp 4 --integrator path"
add "veach-mis|scenes/veach-mis/scene.xml -D res=64 --spp 4"
add "veach-bsdf|scenes/veach-mis/scene.xml -D res=64 --spp 4 --strategy bsdf"
add "veach-light|scenes/veach-mis/scene.xml -D res=64 --spp 4 --strategy light-solid-angle"
add "veach-path|scenes/veach-mis/scene.xml -D res=64 --spp 4 --integrator path"
add "obj-lit|$data/obj/lit.obj --spp 4"

for sampler in independent stratified sobol; do
    for c in "${cases[@]}"; do
        name=${c%%|*}
        # shellcheck disable=SC2086
        "$bin" render ${c#*|} --sampler "$sampler" --seed 7 -o "$out/$name-$sampler.exr" >/dev/null 2>"$out/stderr.txt" ||
            { echo "image_check: $name ($sampler) failed:" >&2; cat "$out/stderr.txt" >&2; exit 1; }
    done
done
rm -f "$out/stderr.txt"
(cd "$out" && sha256sum -- *.exr > SHA256SUMS)
echo "image_check: $(wc -l < "$out/SHA256SUMS") renders in $out/SHA256SUMS"
