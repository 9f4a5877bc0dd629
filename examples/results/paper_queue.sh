#!/bin/bash
# Run the paper preset of the study's scenes on this machine, one part at a time,
# cheapest first, each part a sweep on a LocalCluster of one single-threaded worker per core:
#
#     bash examples/results/paper_queue.sh [PART ...]     # default: the whole queue below
#
# PART is <scene>/<part>, for example u2_vs_N/jtvm. The runs go where the scene scripts look
# for them (runs/examples/<scene>-paper/<part>/, relative to the repository root), so that
#     python examples/<scene>/run.py --paper <part> [<part> ...] --analyze-only --publish
# then analyzes them (the parts not named at the small preset; --analyze-only stops, naming
# them, if some point is not finished instead of running it). Interrupt it at any time
# and start it again: finished points are skipped, the others resume from their checkpoints.
# Each part's progress goes to runs/examples/logs/<scene>_<part>.log, and one line per part
# started and ended to runs/examples/logs/queue.log. Wall minutes on 2 cores (one worker
# each) in queue order, measured (2026-12, numba route) or, in brackets, the dry-run's
# estimate (openactive sweep --dry-run) times 1.4, the measured ratio (the dry-run leaves out
# each run's analysis and the sweep's tail): 7, 25, 29, 20, 26, ~75, [23], 16, [17], 54,
# [54], 28, 42, 48, then melting/abp ~100, melting/pabp ~190, melting/jtvm ~15, ramp/pabp [~30] and the observables' parts [~40] (one worker of two threads,
# niced, beside other work): about 12 h in all (c6_cq0_vs_f at one seed; its ABP part's 54 min had
# CI running beside it, with two seeds and nothing beside it it took 60). The disk parts stepped with Euler dt = 0.02 up to
# u2_vs_N/abp and snapshots, and with dt = 0.1 since (5x fewer steps, for a bias of at most
# 0.16 % through melting: benchmarks/RESULTS.md, scene-dt).
# melting/jtvm_liquid starts from a melted tiling that its scene script makes first: run it
# with python examples/melting/run.py --paper pabp abp jtvm jtvm_liquid (finished parts are
# found, not rerun).
set -u
cd "$(dirname "$0")/../.."
QUEUE=(order_vs_f/jtvm u2_vs_N/jtvm u2_vs_N/spvm sq_over_f2/abp sq_over_f2/pabp u2_vs_N/abp
       u2_vs_N/pabp snapshots/pabp psi6_t/pabp c6_cq0_vs_f/abp order_vs_f/pabp dynamics/abp
       dynamics/pabp c6_cq0_vs_f/pabp melting/abp melting/pabp melting/jtvm ramp/pabp
       observables/jtvm observables/spvm observables/abp observables/pabp)
if [ $# -gt 0 ]; then QUEUE=("$@"); fi
OPENACTIVE=${OPENACTIVE:-openactive}   # the command that runs a sweep
OUT=${OUT:-runs/examples}              # where the scene scripts look (study.default_output)
mkdir -p "$OUT/logs"
for s in "${QUEUE[@]}"; do  # every PART first, before any run starts
  if [ ! -f "examples/${s%/*}/${s#*/}_paper.toml" ]; then
    echo "PART $s: no sweep file examples/${s%/*}/${s#*/}_paper.toml (PART is <scene>/<part>," \
         "for example u2_vs_N/jtvm)" >&2
    exit 2
  fi
done
for s in "${QUEUE[@]}"; do
  scene=${s%/*}; part=${s#*/}
  sweep=examples/${scene}/${part}_paper.toml
  echo "$(date -u +%FT%TZ) start $s" >> "$OUT/logs/queue.log"
  "$OPENACTIVE" sweep "$sweep" -o "$OUT/${scene}-paper/${part}" > "$OUT/logs/${scene}_${part}.log" 2>&1
  rc=$?
  echo "$(date -u +%FT%TZ) end $s rc=$rc" >> "$OUT/logs/queue.log"
  [ $rc -eq 0 ] || echo "$s failed (rc $rc): $OUT/logs/${scene}_${part}.log" >&2
done
