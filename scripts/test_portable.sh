#!/bin/sh
# The whole suite under the variants a machine other than this one may bring (issue: "a suite that passes
# on every machine"): numpy's OpenBLAS kernels for every CPU generation this CPU can run
# (OPENBLAS_CORETYPE: a machine without AVX-512, without AVX2, without AVX), numba compiling for a generic
# x86-64 (NUMBA_CPU_NAME=generic: no FMA, no AVX) and numba's kernels without the compiled-ahead
# extension (ROTORTRIM_AOT=0).
#
#     scripts/test_portable.sh [PYTHON] [PYTEST ARGS...]      (make test-portable)
#
# One line per variant (PASS/FAIL, pytest's summary); the whole log of each in out/portable/NAME.log.
# PORTABLE_VARIANTS="default OPENBLAS_CORETYPE=Haswell ..." runs the ones named instead.
# Exit status 1 if any variant failed.
set -u
py=${1:-.venv/bin/python}
[ $# -gt 0 ] && shift
out=out/portable
mkdir -p "$out"

flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null || true)
has() { case " $flags " in *" $1 "*) return 0 ;; esac; return 1; }
variants="default OPENBLAS_CORETYPE=Prescott OPENBLAS_CORETYPE=Nehalem"
has avx && variants="$variants OPENBLAS_CORETYPE=Sandybridge"
has avx2 && variants="$variants OPENBLAS_CORETYPE=Haswell"
has avx512f && variants="$variants OPENBLAS_CORETYPE=SkylakeX"
has avx512_bf16 && variants="$variants OPENBLAS_CORETYPE=Cooperlake"
variants="$variants NUMBA_CPU_NAME=generic ROTORTRIM_AOT=0"
variants=${PORTABLE_VARIANTS:-$variants}  # a subset, e.g. PORTABLE_VARIANTS="default ROTORTRIM_AOT=0"

status=0
for v in $variants; do
    name=$(echo "$v" | tr '=' '-')
    start=$(date +%s)
    if [ "$v" = default ]; then
        "$py" -m pytest -p no:cacheprovider "$@" > "$out/$name.log" 2>&1
    else
        env "$v" "$py" -m pytest -p no:cacheprovider "$@" > "$out/$name.log" 2>&1
    fi
    rc=$?
    summary=$(grep -E '[0-9]+ (passed|failed|error)' "$out/$name.log" | tail -1)
    if [ $rc -eq 0 ]; then verdict=PASS; else verdict=FAIL; status=1; fi
    printf '%-32s %s (exit %s, %ss): %s\n' "$v" "$verdict" "$rc" "$(( $(date +%s) - start ))" "$summary"
done
exit $status
