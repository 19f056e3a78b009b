#!/usr/bin/env bash
# Renders every preset, and variants that reach each switch of both integrators,
# on the CPU and the GPU at a fixed seed, and prints one SHA-256 of the EXR per
# line. A refactoring that must change no image is checked by running this before
# and after and diffing the two lists (the EXRs are bit-for-bit, so any change to
# the arithmetic shows).
#
#   tests/image-hashes.sh VOLSCOPE_BINARY [cpu|gpu|both] > hashes.txt
#
# The hashes depend on the machine's libm and, for the GPU, on its driver: compare
# lists made on one machine. The GPU needs a Vulkan driver (Mesa's lavapipe will do).
set -euo pipefail
bin=$1
which=${2:-both}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

presets=$("$bin" presets | awk '{print $1}' | grep -E '^[a-z_]+$')
variants=(
  ""
  "render.integrator=volpath"
  "render.integrator=volpath render.max_bounces=1"
)
# Switches of the ray marcher and of volpath, each on a preset that uses it.
extra=(
  "scratchapixel_noise render.march=backward"
  "scratchapixel_noise render.quadrature=energy_conserving"
  "scratchapixel_noise render.termination=roulette"
  "scratchapixel_noise render.termination=cutoff"
  "scratchapixel_noise render.sampler=independent"
  "scratchapixel_noise render.sampler=blue_noise"
  "scratchapixel_noise render.jitter=false render.pixel_jitter=false"
  "scratchapixel_noise render.skip_empty=false"
  "baked_cloud render.bake_light=0"
  "backlit_anisotropic medium.g=0"
  "ms_cloud render.integrator=volpath render.transmittance=delta"
  "ms_cloud render.integrator=volpath render.transmittance=residual_ratio"
  "dense_cloud render.integrator=volpath render.sampler=independent"
)
cases=()
for p in $presets; do
  for v in "${variants[@]}"; do cases+=("$p $v"); done
done
cases+=("${extra[@]}")

backends=()
case $which in
  cpu) backends=(cpu) ;;
  gpu) backends=(gpu) ;;
  both) backends=(cpu gpu) ;;
  *) echo "image-hashes.sh: backend '$which' is not cpu, gpu or both" >&2; exit 2 ;;
esac

for backend in "${backends[@]}"; do
  for c in "${cases[@]}"; do
    read -r preset rest <<<"$c"
    sets=()
    for kv in $rest; do sets+=(--set "$kv"); done
    for path in specialized general; do
      [ "$path" = general ] && [ "$backend" = gpu ] && [ -n "$rest" ] && continue
      flags=()
      [ "$path" = general ] && flags+=(--general)
      f="$out/img.exr"
      rm -f "$f"
      if "$bin" render --preset "$preset" "${sets[@]}" "${flags[@]}" --backend "$backend" \
        --width 40 --height 32 --spp 3 --seed 7 --quiet --out "$f" >"$out/log" 2>&1; then
        h=$(sha256sum "$f" | cut -c1-16)
      else
        h="failed: $(tail -n 1 "$out/log")"
      fi
      echo "$backend $path $preset ${rest:-(as shipped)}: $h"
    done
  done
done
