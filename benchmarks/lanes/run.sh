#!/bin/sh
# bench_lanes: compile plant_level.c and rigid_level.c once per ISA level and run main.c (x86-64,
# GCC or Clang).
#   sh benchmarks/lanes/run.sh
set -e
here=$(dirname "$0")
root="$here/../.."
out=${TMPDIR:-/tmp}/quadsmc-bench-lanes
mkdir -p "$out"
flags="-std=gnu99 -O2 -fno-math-errno -ffp-contract=off -I$root/native/include"
cc $flags -DQS_W=1 -DLEVEL=plant_scalar -c -o "$out/scalar.o" "$here/plant_level.c"
cc $flags -DQS_W=2 -DLEVEL=plant_sse2 -c -o "$out/sse2.o" "$here/plant_level.c"
cc $flags -DQS_W=4 -march=x86-64-v3 -DLEVEL=plant_avx2 -c -o "$out/avx2.o" "$here/plant_level.c"
cc $flags -DQS_W=8 -march=x86-64-v4 -DLEVEL=plant_avx512 -c -o "$out/avx512.o" "$here/plant_level.c"
for level in scalar sse2 avx2 avx512; do
  case $level in
    scalar) f="-DQS_W=1" ;; sse2) f="-DQS_W=2" ;;
    avx2) f="-DQS_W=4 -march=x86-64-v3" ;; avx512) f="-DQS_W=8 -march=x86-64-v4" ;;
  esac
  cc $flags $f -DLEVEL=rigid_$level -c -o "$out/rigid_$level.o" "$here/rigid_level.c"
done
cc $flags -o "$out/bench_lanes" "$here/main.c" "$out"/scalar.o "$out"/sse2.o "$out"/avx2.o \
    "$out"/avx512.o "$out"/rigid_*.o $(ls "$root"/native/src/flight/elementary.c) -lm
"$out/bench_lanes"
